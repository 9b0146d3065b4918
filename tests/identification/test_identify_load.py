"""Load identification on the emulated arm: the routine finds a known payload from the torques
the drives report (lockstep, over the bus, with the drives' torque noise)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from controller.bus import CanopenMaster
from controller.drives import emulate_drives
from controller.identification import (IdentificationError, LoadIdentification, excitation_path,
                                       fit_load, identify_on_master)
from controller.robot import load_robot
from controller.robot.dynamics import ArmDynamics, Payload


@pytest.fixture(scope="module")
def robot():
    return load_robot("sr4c")


@pytest.mark.parametrize("mass, cog_mm", [(3.0, (30.0, -20.0, 90.0)), (1.2, (0.0, 0.0, 40.0))])
def test_identifies_a_known_payload_from_the_drives_torques(robot, mass, cog_mm):
    channel = f"test-ident-{mass}"
    payload = Payload.of(mass, np.array(cog_mm) * 1e-3)
    with emulate_drives(robot, channel=channel, plant="dynamics", payload=payload) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel) as master:
            master.start()
            for _ in range(40):                    # the brakes open
                master.cycle(master.feedback.position)
            estimate = identify_on_master(master, robot)
            assert master.feedback.enabled
            stands = master.feedback.position
    assert abs(estimate.mass - mass) <= 0.02 * mass
    assert np.linalg.norm(estimate.cog - payload.cog) <= 2e-3
    # each value carries its uncertainty, and the truth lies within a few of them
    assert 0 < estimate.mass_std < 0.01 * mass
    assert np.all(estimate.cog_std > 0)
    assert abs(estimate.mass - mass) < 5 * estimate.mass_std + 0.005 * mass
    # the arm ends standing in the safe pose the path starts from
    assert np.allclose(stands, excitation_path(robot, 0.004).pose, atol=math.radians(0.05))
    d = estimate.as_dict()
    assert d["load"].startswith("LOAD(") and d["cog_std_mm"] and d["mass_std"] > 0


def test_the_path_stays_inside_the_limits_and_starts_and_ends_at_rest(robot):
    path = excitation_path(robot, 0.004)
    lim = robot.limits
    assert np.all(path.q >= lim.lower) and np.all(path.q <= lim.upper)
    v = np.diff(np.vstack([path.pose, path.q]), axis=0) / path.period
    assert np.all(np.abs(v) <= 0.501 * lim.velocity)
    assert np.abs(v[0]).max() < 1e-3 and np.abs(v[-1]).max() < 1e-3
    moved = np.ptp(path.q, axis=0) > math.radians(10)
    assert moved.tolist() == [False, False, True, False, True, True]


def test_a_pose_at_a_limit_is_refused_naming_the_axis(robot):
    pose = np.radians([0, 0, 0, 0, 199.0, 0])
    with pytest.raises(ValueError, match="axis 5 \\(J5\\)"):
        excitation_path(robot, 0.004, pose)


def test_bad_recordings_are_refused(robot):
    dyn = ArmDynamics.of_robot(robot)
    q = np.zeros((500, 6))
    with pytest.raises(IdentificationError, match="non-finite"):
        fit_load(dyn, q, np.full((500, 6), np.nan), 0.004)
    with pytest.raises(IdentificationError, match="at least"):
        fit_load(dyn, q[:10], q[:10], 0.004)
    with pytest.raises(IdentificationError, match="\\(N, 6\\)"):
        fit_load(dyn, q, q[:, :5], 0.004)


def test_an_interrupted_run_identifies_nothing(robot):
    run = LoadIdentification(robot, 0.004, robot.description.home)
    for k in range(len(run) // 2):
        run.take(k, run.setpoints[k], np.zeros(6))
    with pytest.raises(IdentificationError, match="did not complete"):
        run.result()
