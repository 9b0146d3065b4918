"""The cabinet on the realtime clock with the rigid-body plant: the kernel in its own process,
the plant stepped by the master's cyclic thread; the arm holds against gravity, the drives
report the gravity torque, and with the servo off the brakes hold."""

from __future__ import annotations

import os

import numpy as np
import pytest

from controller.robot import load_robot
from controller.robot.dynamics import ArmDynamics, Payload, gravity_torque
from controller.runtime import VirtualController
from runtime_helpers import Operator

PAYLOAD = Payload.of(4.0, (0.0, 0.0, 0.06))


def faults(snapshot: dict) -> list[dict]:
    return [a for a in snapshot["alarms"] if a["severity"] == "fault"]


def drive_torque(robot, snapshot: dict) -> np.ndarray:
    """(6,) [N m at the joints] the drives' reported torque (0x6077, % of rated motor torque)."""
    rated = np.array([j.drive.rated_torque for j in robot.joints])
    ratio = np.array([j.gear_ratio for j in robot.joints])
    return np.array([d["torque"] for d in snapshot["drives"]]) / 100.0 * rated * ratio


@pytest.mark.slow
def test_realtime_dynamics_plant_holds_the_arm_and_the_brakes_hold_with_the_servo_off(tmp_path):
    robot = load_robot("sr4c")
    programs = tmp_path / "programs"
    programs.mkdir()
    with VirtualController("sr4c", programs_dir=programs, clock="realtime",
                           channel=f"rt-dyn-realtime-{os.getpid()}",
                           drive_options={"plant": "dynamics", "payload": PAYLOAD}) as c:
        op = Operator(c)
        op.ok("set_load", mass=4.0, cz=60.0)            # the tool's load, declared
        start = op.ok("get_state")
        assert start["state"] == "servo_off" and not faults(start), start["alarms"]
        q0 = np.array(start["joints"])

        op.ready("AUTO", enabling=False)
        op.advance(1.0)                                 # holding, brakes open
        held = op.ok("get_state")
        assert held["state"] == "idle" and held["servo"], (held["state"], held["alarms"])
        assert not faults(held), held["alarms"]
        assert all(d["state"] == "OPERATION_ENABLED" for d in held["drives"]), held["drives"]
        q = np.array(held["joints"])
        assert np.abs(q - q0).max() < 0.01, (q, q0)     # [deg] no sag against gravity
        g = gravity_torque(ArmDynamics.of_robot(robot, PAYLOAD), np.radians(q))
        assert np.abs(g[1]) > 20.0                      # J2 really carries the arm
        rated = np.array([j.drive.rated_torque * j.gear_ratio for j in robot.joints])
        # 0x6077 counts per mille of the rated torque: two counts, or 2 % of the torque
        np.testing.assert_allclose(drive_torque(robot, held), g, rtol=0.02, atol=2e-3 * rated.max())

        op.ok("servo_off")
        assert op.until(lambda: not op.ok("get_state")["servo"], 2.0)
        off = op.ok("get_state")
        op.advance(1.0)
        later = op.ok("get_state")
        assert later["state"] == "servo_off" and not faults(later), later["alarms"]
        assert later["joints"] == off["joints"]         # the brakes hold: not an increment moved
        assert np.abs(np.array(later["joints"]) - q0).max() < 0.01


@pytest.mark.slow
def test_the_4_kg_lemniscate_follows_its_path_in_realtime_as_in_lockstep(tmp_path):
    """The plant does not care which clock paces it: each SYNC is one period of the arm."""
    from controller.runtime.service.run_to_end import run_to_end
    from test_runtime_feedforward import lemniscate_with_payload

    folder = lemniscate_with_payload(tmp_path / "p")
    summaries = {}
    for clock in ("lockstep", "realtime"):
        with VirtualController("sr4c", programs_dir=folder, clock=clock,
                               channel=f"rt-dyn-lem-{clock}-{os.getpid()}",
                               drive_options={"plant": "dynamics", "payload": PAYLOAD}) as c:
            s = c.connect()                             # the tool's load, declared before servo on
            assert s.command("take_control").ok and s.command("set_load", mass=4.0, cz=60.0).ok
            assert s.command("release_control").ok
            s.close()
            summary, _ = run_to_end(c, "lemniscate", timeout=120)
            assert summary.result == "done", (clock, summary.message, summary.alarms)
            assert not [a for a in summary.alarms if a["severity"] == "fault"], summary.alarms
            summaries[clock] = summary
    lockstep, realtime = summaries["lockstep"], summaries["realtime"]
    assert realtime.max_deviation < 1e-4                 # < 0.1 mm, as in lockstep
    np.testing.assert_allclose(realtime.max_following_error, lockstep.max_following_error,
                               rtol=0.1, atol=np.radians(0.0005))
    np.testing.assert_allclose(realtime.max_deviation, lockstep.max_deviation, rtol=0.1, atol=2e-6)
