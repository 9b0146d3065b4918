"""Collision supervision as the vendors tune it: a collision at the active tool's tip where the
sensitivity map says it is visible, SUPERVISION per program section, the API's setting."""

from __future__ import annotations

import itertools
import os

import numpy as np
import pytest

from controller.runtime import VirtualController
from controller.runtime.kernel.states import State
from runtime_helpers import Operator

_channels = itertools.count()
PROBE = """PROGRAM probe
  TOOL T100
  MOVJ A VJ=30% FINE
  MOVJ B VJ=15% FINE
  SUPERVISION(40)
  MOVJ A VJ=15% FINE
  SUPERVISION(100, 100, 100, 100, 100, 100)
  MOVJ B VJ=15% FINE
END
POINTS
  T100 = TOOL(0, 0, 100, 0, 0, 0)
  A = JOINT(0, -10, 30, 0, 50, 0)
  B = JOINT(40, -10, 30, 0, 50, 0)
"""


def cabinet(tmp_path) -> VirtualController:
    folder = tmp_path / "p"
    folder.mkdir(exist_ok=True)
    (folder / "probe.prg").write_text(PROBE, encoding="utf-8")
    # no plant given: the cabinet's default, the dynamics plant
    return VirtualController(clock="lockstep", programs_dir=folder,
                             channel=f"rt-coltune-{os.getpid()}-{next(_channels)}")


def start(c: VirtualController, line: int) -> Operator:
    """Run ``probe`` until the move of ``line`` is under way."""
    op = Operator(c)
    op.ready("AUTO", enabling=False)
    op.ok("load_program", program="probe")
    op.ok("run")
    def moving_on_line() -> bool:
        state = op.ok("get_state")
        return state["line"] == line and max(map(abs, state["joint_velocities"])) > 3.0     # deg/s

    assert op.until(moving_on_line, 60)
    op.advance(0.3)
    assert op.state() == State.RUNNING
    return op


def hit(op: Operator, c: VirtualController, direction, force=50.0, within=0.05) -> dict | None:
    """Inject ``force`` [N] along ``direction`` at the tool's tip; the 0xFF0B alarm, if any came
    within ``within`` [s]."""
    t_hit = c.time
    op.ok("inject_fault", axis=1, kind="collision", force=force, direction=list(direction))
    op.until(lambda: op.state() == State.FAULT, within)
    alarms = [a for a in op.ok("get_state")["alarms"] if a["code"] == "0xFF0B"]
    return alarms[0] | {"after": alarms[0]["time"] - t_hit} if alarms else None


DIRECTIONS = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0), "+z": (0, 0, 1), "-z": (0, 0, -1)}


def test_a_50_n_collision_at_the_tools_tip_alarms_within_50_ms_where_the_map_sees_it(tmp_path):
    """The map at the pose mid-move says along which world directions 50 N at the 100 mm tool's
    tip is detected; each such push stops the program within 50 ms; along the map's weakest
    direction 70 % of the force it names there goes unseen."""
    c = cabinet(tmp_path)
    try:
        op = start(c, line=4)
        m = op.ok("collision_map")
        assert m["in_force"] == [100.0] * 6
        visible = [k for k, f in m["directions_n"].items() if f is not None and f < 0.8 * 50.0]
        assert visible, m
    finally:
        c.shutdown()
    tried = sorted(visible, key=lambda k: -m["directions_n"][k])[:2]      # the two hardest ones seen
    for name in tried:
        c = cabinet(tmp_path)
        try:
            op = start(c, line=4)
            alarm = hit(op, c, DIRECTIONS[name])
            assert alarm is not None and alarm["after"] <= 0.050, (name, m["directions_n"][name], alarm)
            assert "collision detected on axis" in alarm["text"]
        finally:
            c.shutdown()
    assert m["weakest_n"] is not None and m["weakest_n"] > 50.0     # 50 N is not seen everywhere
    c = cabinet(tmp_path)
    try:
        op = start(c, line=4)
        assert hit(op, c, m["weakest"], force=0.7 * m["weakest_n"], within=0.3) is None   # the blind side
        assert op.state() == State.RUNNING
    finally:
        c.shutdown()


def test_supervision_in_a_program_section_lowers_the_threshold_there_only(tmp_path):
    c = cabinet(tmp_path)
    try:
        op = start(c, line=4)                       # before SUPERVISION: the cabinet's 100 %
        before = op.ok("collision_sensitivity")
        assert before["section"] is None and before["in_force"] == [100.0] * 6
        assert op.until(lambda: op.ok("get_state")["line"] == 6, 60)
        op.advance(0.3)
        inside = op.ok("collision_sensitivity")     # SUPERVISION(40) on line 5
        assert inside["section"] == [40.0] * 6
        np.testing.assert_allclose(inside["thresholds_nm"], 0.4 * np.array(before["thresholds_nm"]))
        assert op.until(lambda: op.ok("get_state")["line"] == 8, 60)
        op.advance(0.3)
        assert op.ok("collision_sensitivity")["in_force"] == [100.0] * 6
        op.wait_state(State.IDLE, 60)
        after = op.ok("collision_sensitivity")
        assert after["section"] is None and after["in_force"] == [100.0] * 6    # ended with the run
    finally:
        c.shutdown()


def test_a_force_the_default_lets_through_trips_the_section_at_40_percent(tmp_path):
    """Straight down at the tool's tip with 60 % of what 100 % sensitivity needs there: ignored
    outside the section, an alarm inside SUPERVISION(40)."""
    for line, expected in ((4, False), (6, True)):
        c = cabinet(tmp_path)
        try:
            op = start(c, line=line)
            m = op.ok("collision_map")
            at_100 = m["directions_n"]["-z"] / (m["in_force"][0] / 100.0)
            alarm = hit(op, c, (0, 0, -1), force=0.6 * at_100, within=0.2)
            assert (alarm is not None) == expected, (line, m, alarm)
        finally:
            c.shutdown()


def test_the_api_setting_is_validated_and_off_on_the_inertia_plant(tmp_path):
    c = cabinet(tmp_path)
    try:
        op = Operator(c)
        op.ok("take_control")
        assert op.ok("set_collision_sensitivity", percent=[50, 50, 80, 150, 150, 150])["cabinet"] == \
            [50.0, 50.0, 80.0, 150.0, 150.0, 150.0]
        for bad, text in (([1, 2], "one percentage for every axis or six"),
                          (900, "0 (off) to 500"), ([1, 2, 3, 4, 5, float("nan")], "finite"),
                          (["a"] * 6, "number")):
            reply = op.cmd("set_collision_sensitivity", percent=bad)
            assert not reply.ok and text in str(reply.error), (bad, reply.error)
        assert op.ok("collision_sensitivity")["cabinet"] == [50.0, 50.0, 80.0, 150.0, 150.0, 150.0]
        reply = op.cmd("inject_fault", axis=1, kind="collision", direction=[0, 0])
        assert not reply.ok and "3 numbers" in str(reply.error)
    finally:
        c.shutdown()
    c = VirtualController(clock="lockstep", programs_dir=tmp_path / "p", plant="inertia",
                          channel=f"rt-coltune-{os.getpid()}-{next(_channels)}")
    try:
        op = Operator(c)
        op.ok("take_control")
        reply = op.cmd("set_collision_sensitivity", percent=50)
        assert not reply.ok and "--plant dynamics" in str(reply.error)
        reply = op.cmd("set_collision_retract", on=True)             # no collision stop to retract after
        assert not reply.ok and "--plant dynamics" in str(reply.error)
        assert op.ok("collision_sensitivity")["supervised"] is False
    finally:
        c.shutdown()
