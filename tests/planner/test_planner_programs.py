"""Programs that check clean are planned, or refused with a PlanningError that says where:
never another exception. Moves repeated, to where the robot already is, and duplicated lines
(issue 12, item 9: a duplicated ``MOVJ A VJ=40% Z=20mm`` crashed ``concatenate``)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from controller.errors import PlanningError
from controller.language import Interpreter, check_text
from controller.language.actions import Motion
from controller.language.interpreter import dry_run
from controller.language.lexer import split_lines
from controller.planner import Planner

POINTS = ("POINTS\n"
          "  HOME = JOINT(0, 0, 0, 0, 30, 0)\n"
          "  A = CART(380, -220, 300, 180, 0, 0)\n"
          "  B = CART(380, 220, 300, 180, 0, 90) CONF=FUN\n"
          "  C = CART(450, 0, 350, 180, 0, 45)\n"
          "  G = TOOL(0, 0, 50, 0, 0, 0)\n")
TERMINATION = ["", " Z=20mm", " Z=5mm", " FINE", " Z=0mm"]
MOVES = ["MOVJ HOME VJ=40%", "MOVJ A VJ=40%", "MOVJ B VJ=60%", "MOVL A V=200mm/s",
         "MOVL B V=300mm/s", "MOVL C V=250mm/s", "MOVL OFFS(A, 0, 0, 0) V=200mm/s",
         "MOVL OFFS(C, 0, 0, 20) V=100mm/s", "MOVC A C V=150mm/s", "MOVS A C B V=200mm/s",
         "MOVS C A V=100mm/s"]


def _plan(text: str, planner: Planner, robot) -> None:
    """Check, run and plan ``text``; assert it plans or fails with a PlanningError at a line."""
    program, errors = check_text(text, "g.prg", robot)
    if errors:
        return      # not what this test is about: the language tests cover the checker
    actions = dry_run(Interpreter(program, robot))
    requests = [a.request for a in actions if isinstance(a, Motion)]
    try:
        trajectory = planner.plan(requests, robot.home)
    except PlanningError as exc:
        assert exc.source is not None, exc
        assert 1 <= exc.source.line <= len(split_lines(text)), exc
        return
    assert len(trajectory) >= 1
    assert np.all(np.diff(trajectory.t) > 0)
    assert np.all(np.isfinite(trajectory.q))


@st.composite
def programs(draw):
    """Motions drawn from a few points, each possibly repeated, with zones and FINE."""
    lines = ["PROGRAM g"]
    if draw(st.booleans()):
        lines.append("  TOOL G")
    for _ in range(draw(st.integers(1, 5))):
        line = "  " + draw(st.sampled_from(MOVES)) + draw(st.sampled_from(TERMINATION))
        lines += [line] * draw(st.integers(1, 3))           # duplicated: zero-length moves
    return "\n".join(lines + ["END"]) + "\n" + POINTS


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(programs())
def test_clean_programs_plan_or_refuse_with_a_position(planner, robot, text):
    _plan(text, planner, robot)


@pytest.mark.parametrize("move", ["MOVJ A VJ=40% Z=20mm", "MOVL A V=200mm/s Z=20mm",
                                  "MOVJ A VJ=40%", "MOVL A V=200mm/s FINE"])
def test_a_duplicated_move_plans_and_waits_nowhere(planner, robot, move):
    """The second of two equal lines goes nowhere: the plan is that of one move, no crash."""
    once = f"PROGRAM g\n  MOVJ HOME VJ=50%\n  {move}\n  MOVL C V=200mm/s\nEND\n" + POINTS
    twice = once.replace(f"  {move}\n", f"  {move}\n  {move}\n")
    plans = []
    for text in (once, twice):
        program, errors = check_text(text, "g.prg", robot)
        assert errors == []
        requests = [a.request for a in dry_run(Interpreter(program, robot))
                    if isinstance(a, Motion)]
        plans.append(planner.plan(requests, robot.home))
    assert np.allclose(plans[1].q[-1], plans[0].q[-1], atol=1e-9)
    # a move to where the robot is adds at most a short stop, never a motion of its own
    assert plans[1].duration <= plans[0].duration + 0.5
