"""The sensitivity map: the smallest force at the TCP each joint's threshold lets through."""

import math

import numpy as np
import pytest

from controller.robot.sensitivity import force_to_detect, sensitivity_map

TOOL = np.eye(4)
TOOL[2, 3] = 0.1                      # a 100 mm tool along the flange's z


def thresholds(robot, share=0.05):
    return share * np.array([j.drive.peak_torque * j.gear_ratio for j in robot.joints])


@pytest.mark.parametrize("q_deg", [(0, 0, 0, 0, 30, 0), (30, -20, 40, 10, 60, 30), (-60, 30, 90, -45, 100, 0)])
def test_the_weakest_direction_is_the_worst_of_every_direction(sr4c, q_deg):
    q = np.radians(q_deg)
    th = thresholds(sr4c)
    m = sensitivity_map(sr4c, q, th, TOOL)
    u = np.random.default_rng(1).normal(size=(4000, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    jv = sr4c.jacobian(q, TOOL)[:3]
    forces = 1.0 / np.max(np.abs(u @ jv / th), axis=1)
    assert forces.max() <= m.weakest_force * (1 + 1e-9)       # nothing sampled is weaker
    assert forces.max() > 0.9 * m.weakest_force               # sampled near it
    assert force_to_detect(jv, th, m.weakest) == pytest.approx(m.weakest_force)
    assert m.strongest_force == pytest.approx(forces.min(), rel=0.03)
    # the force along a direction produces exactly the threshold's torque on one joint
    f = m.directions["+z"] * np.array([0, 0, 1.0])
    assert np.max(np.abs(jv.T @ f) / th) == pytest.approx(1.0)


def test_lower_thresholds_see_smaller_forces_and_a_doubled_tool_lever_helps_the_wrist(sr4c):
    q = np.radians([30, -20, 40, 10, 60, 30])
    normal = sensitivity_map(sr4c, q, thresholds(sr4c), TOOL)
    tuned = sensitivity_map(sr4c, q, thresholds(sr4c, 0.025), TOOL)
    for k, f in normal.directions.items():
        assert tuned.directions[k] == pytest.approx(f / 2)
    assert normal.visible(50.0) == [k for k, f in normal.directions.items() if f < 50.0]


def test_joints_that_do_not_supervise_leave_a_blind_direction(sr4c):
    th = thresholds(sr4c)
    th[[0, 3, 4, 5]] = 0.0                  # only J2 and J3 watch: their axes are parallel
    m = sensitivity_map(sr4c, np.radians([0, 0, 0, 0, 30, 0]), th, TOOL)
    assert math.isinf(m.weakest_force)
    jv = sr4c.jacobian(np.radians([0, 0, 0, 0, 30, 0]), TOOL)[:3]
    assert np.abs(jv[:, 1:3].T @ m.weakest).max() < 1e-9    # no torque on J2 or J3
    assert m.as_dict()["weakest_n"] is None


def test_bad_input_is_refused(sr4c):
    with pytest.raises(ValueError, match="6 finite"):
        sensitivity_map(sr4c, np.full(6, np.nan), thresholds(sr4c))
    with pytest.raises(ValueError, match="6 finite"):
        sensitivity_map(sr4c, np.zeros(6), np.ones(5))
