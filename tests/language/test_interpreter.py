"""The interpreter: one instruction at a time, actions in SI units, lines, stack, limits."""

import numpy as np
import pytest

from controller.errors import ProgramError, ProgramErrors
from controller.language import (IOState, Interpreter, Motion, SetOutput, WaitInput, WaitTime,
                                 parse)
from controller.language.interpreter import dry_run
from controller.planner.requests import CartesianTarget, JointTarget, MoveJ, MoveL, MoveS

TABLE = """END
POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  A = CART(380, -220, 300, 180, 0, 0)
  B = CART(380, 220, 300, 180, 0, 90) CONF=FUN
  C = CART(80, 0, 150, 180, 0, 0)
  GRIP = TOOL(0, 0, 100, 0, 0, 0)
  TABLE = FRAME(300, -100, 150, 0, 0, 0)
"""


def program(body: str, name: str = "t") -> object:
    return parse(f"PROGRAM {name}\n{body}{TABLE}", f"{name}.prg")


def run(body: str, robot, inputs=(False,) * 16, **kw):
    interp = Interpreter(program(body), robot, **kw)
    return interp, dry_run(interp, inputs)


def test_moves_come_in_si_units_with_their_source(robot):
    interp, actions = run("  MOVJ HOME VJ=20% FINE\n  MOVL A V=250mm/s Z=5mm ACC=50%\n"
                          "  MOVS A B A V=100mm/s\n", robot)
    j, l, s = (a.request for a in actions)
    assert isinstance(j, MoveJ) and isinstance(j.target, JointTarget)
    assert j.velocity == pytest.approx(0.2) and j.zone.fine
    np.testing.assert_allclose(j.target.q, np.radians([0, 0, 0, 0, 30, 0]))
    assert isinstance(l, MoveL) and l.speed == pytest.approx(0.25)
    assert l.zone.radius == pytest.approx(0.005) and l.acceleration == pytest.approx(0.5)
    assert isinstance(l.target, CartesianTarget)
    np.testing.assert_allclose(l.target.pose[:3, 3], [0.38, -0.22, 0.3])
    assert isinstance(s, MoveS) and len(s.points) == 3 and s.points[1].config == "FUN"
    assert (l.source.file, l.source.line, l.source.column) == ("t.prg", 3, 3)
    assert l.source.text == "MOVL A V=250mm/s Z=5mm ACC=50%"


def test_tool_frame_and_speed_apply_to_the_moves_after_them(robot):
    _, actions = run("  TOOL GRIP\n  FRAME TABLE\n  SPEED 50%\n  MOVL OFFS(C, 0, 0, -10) "
                     "V=200mm/s\n", robot)
    req = actions[0].request
    np.testing.assert_allclose(req.tool[:3, 3], [0, 0, 0.1])
    np.testing.assert_allclose(req.target.pose[:3, 3], [0.38, -0.1, 0.29], atol=1e-12)
    assert req.speed == pytest.approx(0.1)


def test_one_instruction_at_a_time_and_the_current_line(robot):
    interp = Interpreter(program("  VAR n = 0\n  SET DO[3]=ON\n  WAIT 0.5s\n"
                                 "  MOVJ HOME VJ=10%\n"), robot)
    assert interp.line == 2                      # before the first call: the first instruction
    a = interp.next()
    assert isinstance(a, SetOutput) and (a.index, a.value) == (3, True) and interp.line == 3
    a = interp.next()
    assert isinstance(a, WaitTime) and a.seconds == pytest.approx(0.5) and interp.line == 4
    assert isinstance(interp.next(), Motion) and interp.line == 5
    assert interp.next() is None and interp.finished
    assert interp.next() is None


def test_wait_for_an_input_with_timeout_and_timedout(robot):
    interp = Interpreter(program("  WAIT DI[2]=ON AND NOT DI[3] TIMEOUT=2s\n"
                                 "  IF TIMEDOUT THEN\n    SET DO[1]=ON\n  ELSE\n"
                                 "    SET DO[2]=ON\n  ENDIF\n"), robot)
    wait = interp.next()
    assert isinstance(wait, WaitInput) and wait.timeout == pytest.approx(2.0)
    assert wait.text == "DI[2]=ON AND NOT DI[3]"
    inputs = [False] * 16
    assert not wait.satisfied(inputs)
    inputs[1] = True
    assert wait.satisfied(inputs)
    inputs[2] = True
    assert not wait.satisfied(inputs)
    after = interp.next(IOState(timed_out=True))
    assert after.index == 1                       # the timeout branch


def test_if_and_while_read_the_inputs_given(robot):
    body = "  IF DI[5] THEN\n    SET DO[5]=ON\n  ELSE\n    SET DO[6]=ON\n  ENDIF\n"
    on = [False] * 16
    on[4] = True
    assert run(body, robot, tuple(on))[1][0].index == 5
    assert run(body, robot)[1][0].index == 6


def test_loops_and_expressions(robot):
    body = ("  VAR total = 0\n  FOR i = 1 TO 5 STEP 2\n    total = total + i * 10\n  ENDFOR\n"
            "  LOOP 2\n    total = total - 1\n  ENDLOOP\n"
            "  WHILE total MOD 7 <> 0\n    total = total + 1\n  ENDWHILE\n"
            "  SET DO[ROUND(total / 14)]=ON\n")
    # total = 10+30+50 = 90, -2 = 88, up to 91; DO[round(6.5)] = DO[7]
    assert run(body, robot)[1][0].index == 7


def test_runaway_loop_is_stopped_by_the_step_limit(robot):
    interp = Interpreter(program("  VAR n = 0\n  WHILE n >= 0\n    n = n + 1\n  ENDWHILE\n"),
                         robot, step_limit=1000)
    with pytest.raises(ProgramError) as info:
        interp.next()
    assert info.value.message == ("endless loop: 1000 instructions ran without a motion or a "
                                  "WAIT; make the loop end, or add a WAIT to it")
    assert (info.value.line, info.value.column) == (3, 3)      # the WHILE
    assert interp.finished and interp.next() is None


def test_a_loop_that_waits_is_no_runaway(robot):
    interp = Interpreter(program("  LOOP\n    WAIT 1ms\n  ENDLOOP\n"), robot, step_limit=10)
    for _ in range(50):
        assert isinstance(interp.next(), WaitTime)


def test_call_runs_the_other_program_with_its_own_points_and_stack(robot, folder):
    folder.write("inner", "PROGRAM inner\n  MOVJ P VJ=10%\nEND\nPOINTS\n"
                          "  P = JOINT(10, 0, 0, 0, 30, 0)\n")
    outer = folder.write("outer", "PROGRAM outer\n  SET DO[1]=ON\n  CALL inner\n"
                                  "  SET DO[2]=ON\nEND\n")
    interp = Interpreter(folder.lib.load("outer"), robot, folder.lib)
    assert interp.next().index == 1
    move = interp.next()
    np.testing.assert_allclose(move.request.target.q[0], np.radians(10))
    assert [(s.file, s.line) for s in interp.stack] == [(str(outer), 3),
                                                        (str(folder.path / "inner.prg"), 2)]
    assert interp.next().index == 2 and len(interp.stack) == 1


def test_recursion_is_limited(robot, folder):
    folder.write("again", "PROGRAM again\n  WAIT 1ms\n  CALL again\nEND\n")
    interp = Interpreter(folder.lib.load("again"), robot, folder.lib, max_call_depth=5)
    with pytest.raises(ProgramError, match="CALL nesting deeper than 5") as info:
        dry_run(interp)
    assert info.value.line == 3


def test_a_program_with_errors_never_starts(robot):
    with pytest.raises(ProgramErrors, match="undefined point 'NOPE'"):
        Interpreter(program("  MOVL NOPE V=10mm/s\n"), robot)


def test_start_from_a_line_runs_the_declarations_above_it(robot):
    body = "  VAR n = 4\n  SET DO[1]=ON\n  SET DO[n]=ON\n  IF n > 1 THEN\n    WAIT 1s\n  ENDIF\n"
    interp = Interpreter(program(body), robot, start_line=4)
    assert interp.line == 4 and interp.next().index == 4
    with pytest.raises(ProgramError, match="cannot start at line 6: it is inside the IF at line 5"):
        Interpreter(program(body), robot, start_line=6)


def test_computed_points_out_of_reach_stop_with_the_line(robot):
    interp = Interpreter(program("  VAR far = 2000\n  MOVL OFFS(A, far, 0, 0) V=100mm/s\n"), robot)
    with pytest.raises(ProgramError, match=r"point OFFS\(A, \.\.\.\) is out of reach") as info:
        interp.next()
    assert (info.value.line, info.value.column) == (3, 8)


def test_division_by_zero_at_run_time(robot):
    interp = Interpreter(program("  VAR z = 0\n  VAR r = 1 / z\n"), robot)
    with pytest.raises(ProgramError, match="division by zero"):
        interp.next()


def test_a_called_program_inherits_tool_frame_speed_and_they_end_with_it(robot, folder):
    folder.write("inner", "PROGRAM inner\n  MOVJ P VJ=50%\n  TOOL T\n  SPEED 10%\n  MOVJ P VJ=50%\n"
                          "END\nPOINTS\n  P = JOINT(10, 0, 0, 0, 30, 0)\n  T = TOOL(0, 0, 50, 0, 0, 0)\n")
    folder.write("outer", "PROGRAM outer\n  TOOL G\n  SPEED 50%\n  CALL inner\n  MOVJ P VJ=50%\n"
                          "END\nPOINTS\n  P = JOINT(0, 0, 0, 0, 30, 0)\n  G = TOOL(0, 0, 100, 0, 0, 0)\n")
    moves = [a.request for a in dry_run(Interpreter(folder.lib.load("outer"), robot, folder.lib))]
    assert [m.velocity for m in moves] == pytest.approx([0.25, 0.05, 0.25])
    assert [m.tool[2, 3] for m in moves] == pytest.approx([0.1, 0.05, 0.1])


def test_movs_mode_control_uses_the_points_as_control_vertices(robot):
    _, actions = run("  MOVS A B A V=100mm/s MODE=CONTROL\n  MOVS A B V=100mm/s MODE=THROUGH\n", robot)
    assert [a.request.mode for a in actions] == ["control", "interpolate"]


def test_computed_speeds_are_checked_when_they_are_computed(robot):
    interp = Interpreter(program("  VAR v = -5\n  MOVL A V=(v * 10)mm/s\n"), robot)
    with pytest.raises(ProgramError) as info:
        interp.next()
    assert info.value.message == ("V=-50mm/s is out of range: it must be above 0mm/s and at most "
                                  "2000mm/s")
    assert (info.value.line, info.value.column) == (3, 12)


def test_conf_becomes_the_ik_hint_of_a_cartesian_point(robot):
    _, actions = run("  MOVJ B VJ=50%\n  MOVL A V=100mm/s\n", robot)
    hinted, plain = (a.request.target for a in actions)
    assert robot.branch_of(hinted.q_hint) == 0            # B is CONF=FUN: front up noflip
    np.testing.assert_allclose(robot.fk(hinted.q_hint), hinted.pose, atol=1e-9)
    assert plain.q_hint is None                           # A names no configuration
