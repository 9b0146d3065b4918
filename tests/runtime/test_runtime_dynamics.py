"""The cabinet on the rigid-body plant: collision detection, no false alarms, feed-forward, LOAD."""

from __future__ import annotations

import itertools
import os
from pathlib import Path

import numpy as np
import pytest

from controller.robot.dynamics import Payload
from controller.runtime import VirtualController
from controller.runtime.service.run_to_end import run_to_end
from controller.runtime.kernel.states import State
from runtime_helpers import Operator

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
PAYLOAD = Payload.of(4.0, (0.0, 0.0, 0.06))
_channels = itertools.count()


def shipped_programs(folder: Path, load: bool) -> Path:
    """A copy of the shipped programs (and cell files); with ``LOAD(4, 0, 0, 60)`` first if ``load``."""
    folder.mkdir(exist_ok=True)
    for f in (p for p in PROGRAMS.iterdir() if p.is_file()):   # not programs/demos/
        text = f.read_text(encoding="utf-8")
        if load and f.suffix == ".prg":
            lines = text.split("\n")
            at = next(i for i, line in enumerate(lines) if line.upper().startswith("PROGRAM "))
            lines.insert(at + 1, "  LOAD(4, 0, 0, 60)")
            text = "\n".join(lines)
        (folder / f.name).write_text(text, encoding="utf-8")
    return folder


def cabinet(folder: Path, payload: Payload | None) -> VirtualController:
    options = {"plant": "dynamics", **({"payload": payload} if payload else {})}
    return VirtualController(clock="lockstep", programs_dir=folder, cell_file=folder / "cell.yaml",
                             channel=f"rt-dyn-{os.getpid()}-{next(_channels)}", drive_options=options)


def test_a_50_n_collision_mid_program_raises_the_alarm_within_50_ms_and_stops(tmp_path):
    c = cabinet(shipped_programs(tmp_path / "p", load=True), PAYLOAD)
    try:
        op = Operator(c)
        op.ready("AUTO", enabling=False)
        op.ok("load_program", program="lemniscate")
        op.ok("run")
        op.advance(1.0)
        assert op.until(lambda: np.abs(c.kernel.feedback.velocity).max() > 0.2, 30.0)   # mid-program, moving
        assert op.state() == State.RUNNING
        t_hit = c.time
        op.ok("inject_fault", axis=1, kind="collision")
        assert op.until(lambda: op.state() == State.FAULT, 0.5)
        alarms = [a for a in op.ok("get_state")["alarms"] if a["code"] == "0xFF0B"]
        assert alarms, op.ok("get_state")["alarms"]
        assert alarms[0]["time"] - t_hit <= 0.050
        assert "collision detected on axis" in alarms[0]["text"]
        assert op.until(lambda: np.abs(c.kernel.feedback.velocity).max() < 1e-3, 2.0)   # it stopped
        op.ok("reset")                            # the obstacle is taken away with the reset
        op.ok("servo_on")
        op.ok("continue")
        op.wait_state(State.IDLE, 60)
        assert c.kernel.supervisor.program_state == "done"
    finally:
        c.shutdown()


@pytest.mark.parametrize("load", [False, True], ids=["no payload", "4 kg payload"])
def test_no_false_collision_alarm_over_the_shipped_programs_at_100_percent(tmp_path, load):
    folder = shipped_programs(tmp_path / "p", load)
    for program in ("pick_place", "palletise", "lemniscate"):
        c = cabinet(folder, PAYLOAD if load else None)
        try:
            summary, _ = run_to_end(c, program, override=100.0, timeout=600)
            assert summary.result == "done", (program, summary.message, summary.alarms)
            assert not [a for a in summary.alarms if a["code"] == "0xFF0B"]
            assert summary.max_deviation < 1e-4, program    # < 0.1 mm with the feed-forward
            assert c.port.kernel.collision.peak_level.max() < 0.8   # a margin below the threshold
        finally:
            c.shutdown()


def test_a_missing_load_trips_motion_supervision_and_servo_off_holds_the_arm(tmp_path):
    """The flange carries 4 kg, the program says no LOAD: the model misses 4 kg of gravity."""
    c = cabinet(shipped_programs(tmp_path / "p", load=False), PAYLOAD)
    try:
        op = Operator(c)
        op.ready("AUTO", enabling=False)
        assert op.until(lambda: op.state() == State.FAULT, 0.5)
        alarm = [a for a in op.ok("get_state")["alarms"] if a["code"] == "0xFF0B"][0]
        assert alarm["axis"] in (2, 3, 5)                # an axis that carries the payload's weight
        op.ok("reset")
        assert op.state() == State.SERVO_OFF
        held = c.kernel.feedback.position.copy()
        op.advance(10.0)
        np.testing.assert_array_equal(c.kernel.feedback.position, held)   # the brakes hold
    finally:
        c.shutdown()


def test_set_load_gives_the_model_the_payload_before_any_program(tmp_path):
    c = cabinet(shipped_programs(tmp_path / "p", load=False), PAYLOAD)
    try:
        op = Operator(c)
        bad = op.cmd("set_load", mass=4.0, cx=0.0, cy=1900.0, cz=900.0)
        assert not bad.ok and "2.1 m from the flange" in str(bad.error)
        op.ok("set_load", mass=4.0, cz=60.0)
        op.ready("AUTO", enabling=False)
        op.advance(1.0)
        assert op.state() == State.IDLE              # the model knows the 4 kg: no collision alarm
        op.ok("release_control")
        summary, _ = run_to_end(c, "pick_place", timeout=600)   # a program without LOAD keeps it
        assert summary.result == "done" and summary.max_deviation < 1e-4
        assert c.port.kernel.feedforward.payload.mass == pytest.approx(4.0)
    finally:
        c.shutdown()
