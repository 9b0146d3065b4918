"""The opt-in reaction after a collision stop: a short retract back along the path.

Lockstep, the dynamics plant (the cabinet's default): a straight MOVL under a 100 mm tool, a
50 N obstacle at the tool's tip against the motion mid-move. With the retract on, once the stop
has brought the arm to rest it goes the retract distance back along the path it came, then the
drives go off with the collision alarm kept and nothing moves; with it off nothing moves after
the stop."""

from __future__ import annotations

import itertools
import os

import numpy as np
import pytest

from controller.runtime import VirtualController
from controller.runtime.kernel.states import State
from runtime_helpers import Operator

_channels = itertools.count()
LINE = """PROGRAM line
  TOOL T100
  MOVJ A VJ=30% FINE
  MOVL B V=150mm/s FINE
END
POINTS
  T100 = TOOL(0, 0, 100, 0, 0, 0)
  A = CART(450, -200, 500, 180, 0, 180)
  B = CART(450, 200, 500, 180, 0, 180)
"""
TOOL = np.eye(4)
TOOL[2, 3] = 0.100


def cabinet(tmp_path, program: str = LINE) -> VirtualController:
    folder = tmp_path / "p"
    folder.mkdir(exist_ok=True)
    (folder / "line.prg").write_text(program, encoding="utf-8")
    return VirtualController(clock="lockstep", programs_dir=folder,
                             channel=f"rt-retract-{os.getpid()}-{next(_channels)}")


def tip(c: VirtualController) -> np.ndarray:
    """The tool tip where the drives say the arm is (3,) [m]."""
    return c.robot.fk(np.asarray(c.kernel.feedback.position, dtype=float), tool=TOOL)[:3, 3]


def collide(tmp_path, retract_mm: float | None, program: str = LINE):
    """Run ``line`` to mid-MOVL, push 50 N against the motion, follow the tool tip for 2 s;
    returns (tips (N, 3) [m] from the push on, the MOVL's direction, the cabinet's state, the
    collision alarms, collision_sensitivity's reply, the tips a further 1 s on)."""
    c = cabinet(tmp_path, program)
    try:
        op = Operator(c)
        op.ready("AUTO", enabling=False)
        if retract_mm is not None:
            op.ok("set_collision_retract", on=True, distance_mm=retract_mm)
        op.ok("load_program", program="line")
        op.ok("run")
        moving = program.splitlines().index(next(ln for ln in program.splitlines() if "MOVL" in ln)) + 1
        assert op.until(lambda: op.ok("get_state")["line"] == moving, 60)
        op.advance(1.0)                                    # mid-MOVL, at its speed
        assert op.state() == State.RUNNING
        p0 = tip(c)
        op.advance(0.1)
        direction = tip(c) - p0
        direction /= np.linalg.norm(direction)
        tips = []
        op.ok("inject_fault", axis=1, kind="collision", force=50.0)
        op.until(lambda: tips.append(tip(c)) and False, 2.0)
        assert op.state() == State.FAULT
        state = op.ok("get_state")
        alarms = [a for a in state["alarms"] if a["code"] == "0xFF0B"]
        info = op.ok("collision_sensitivity")
        after = []
        op.until(lambda: after.append(tip(c)) and False, 1.0)
        enabled = c.kernel.feedback.enabled
        return np.array(tips), direction, alarms, info, np.array(after), enabled
    finally:
        c.shutdown()


def _went_back(tips: np.ndarray, direction: np.ndarray, distance: float) -> None:
    """From where the stop brought the tool tip to rest (the farthest along the motion) it
    ended ``distance`` [m] back along the straight MOVL, within 0.5 mm."""
    ahead = (tips - tips[0]) @ direction
    stop = tips[int(np.argmax(ahead))]
    back = tips[-1] - stop
    assert np.linalg.norm(back) == pytest.approx(distance, abs=0.0005)
    assert back @ direction == pytest.approx(-distance, abs=0.0005)          # along the path, back
    off_line = back - (back @ direction) * direction
    assert np.linalg.norm(off_line) < 0.0005                                 # on the MOVL's line


def test_with_the_retract_on_the_arm_goes_back_along_its_path_then_stands(tmp_path):
    tips, direction, alarms, info, after, enabled = collide(tmp_path, 5.0)
    assert alarms, "the collision was not detected"
    _went_back(tips, direction, 0.005)
    assert info["retract_mm"]["in_force"] == 5.0
    assert info["retract_mm"]["last"] == pytest.approx(5.0, abs=0.5)
    assert not enabled                                                       # drives off, brakes on
    assert np.max(np.linalg.norm(after - tips[-1], axis=1)) < 5e-5           # nothing moves after
    active = [a for a in alarms if a.get("active", True)]
    assert active and "collision detected on axis" in active[0]["text"]      # the alarm is kept


def test_with_the_retract_off_nothing_moves_after_the_stop(tmp_path):
    tips, direction, alarms, info, after, enabled = collide(tmp_path, None)
    assert alarms, "the collision was not detected"
    assert info["retract_mm"]["in_force"] == 0.0 and info["retract_mm"]["last"] is None
    ahead = (tips - tips[0]) @ direction
    stop = tips[int(np.argmax(ahead))]
    rest = tips[int(np.argmax(ahead)):]
    assert np.max(np.linalg.norm(rest - stop, axis=1)) < 5e-5                # no motion after the stop
    assert np.max(np.linalg.norm(after - stop, axis=1)) < 5e-5
    assert not enabled


def test_supervision_retract_in_a_program_section_sets_the_distance_there(tmp_path):
    """SUPERVISION(...) RETRACT=12mm before the MOVL, the cabinet's retract off: 12 mm back."""
    program = LINE.replace("  MOVL B", "  SUPERVISION(100) RETRACT=12mm\n  MOVL B")
    tips, direction, alarms, info, after, enabled = collide(tmp_path, None, program)
    assert alarms and not enabled
    _went_back(tips, direction, 0.012)
    assert info["retract_mm"]["cabinet"] == 0.0 and info["retract_mm"]["last"] == pytest.approx(12.0, abs=0.5)
    assert np.max(np.linalg.norm(after - tips[-1], axis=1)) < 5e-5


def test_an_e_stop_during_the_retract_ends_it_where_it_is(tmp_path):
    """20 mm back at 25 mm/s takes most of a second: an E-stop 0.3 s after the push stops it
    part of the way back, for good."""
    c = cabinet(tmp_path)
    try:
        op = Operator(c)
        op.ready("AUTO", enabling=False)
        op.ok("set_collision_retract", on=True, distance_mm=20.0)
        op.ok("load_program", program="line")
        op.ok("run")
        assert op.until(lambda: op.ok("get_state")["line"] == 4, 60)
        op.advance(1.0)
        pushed = tip(c)
        op.ok("inject_fault", axis=1, kind="collision", force=50.0)
        op.advance(0.3)
        assert op.state() == State.FAULT and c.kernel.collision_desk.retract.engaged
        moving = tip(c)
        op.ok("estop", pressed=True)
        op.advance(0.5)
        rest = tip(c)
        assert op.state() == State.ESTOP and not c.kernel.collision_desk.retract.engaged
        assert not c.kernel.feedback.enabled
        op.advance(0.5)
        assert np.linalg.norm(tip(c) - rest) < 5e-5                      # nothing moves after
        assert np.linalg.norm(rest - moving) < 0.0005                    # it braked where it was,
        assert 0.001 < np.linalg.norm(rest - pushed) < 0.015             # part of the way back
        assert op.ok("collision_sensitivity")["retract_mm"]["last"] is None      # cut short
    finally:
        c.shutdown()


def test_the_retract_setting_is_validated_and_off_by_default(tmp_path):
    c = cabinet(tmp_path)
    try:
        op = Operator(c)
        assert op.ok("collision_sensitivity")["retract_mm"]["in_force"] == 0.0     # off by default
        for args, text in (({"on": True, "distance_mm": 60.0}, "50"), ({"on": True, "distance_mm": float("nan")},
                           "finite"), ({"on": True, "distance_mm": -1.0}, "0.1"), ({"distance_mm": 5.0}, "on"),
                           ({"on": "yes"}, "bool")):
            reply = op.cmd("set_collision_retract", **args)
            assert not reply.ok and text in str(reply.error), (args, reply.error)
        assert op.ok("set_collision_retract", on=True)["retract_mm"]["cabinet"] == 5.0           # the default
        assert op.ok("set_collision_retract", on=False)["retract_mm"]["in_force"] == 0.0
    finally:
        c.shutdown()
    # (the inertia plant refuses it: tests/runtime/test_runtime_collision_tuning.py)
