"""Holding one IK branch along the paper's lemniscate (what the planner does with ik_branches)."""

import numpy as np
import pytest

from controller.motion.rotations import pose_to_matrix
from controller.robot import BRANCH_LABELS


@pytest.fixture(scope="module")
def lemniscate():
    """The 316 vertices of ROBOT.md's lemniscate with its orientation ramp, (316, 4, 4) m."""
    i = np.arange(316)
    t = 2 * np.pi * i / 316
    y = 100 * np.cos(t) / (1 + np.sin(t) ** 2)
    z = 715 + 100 * np.sin(t) * np.cos(t) / (1 + np.sin(t) ** 2)
    xyz = np.stack([np.full(316, 420.0), y, z], axis=1) * 1e-3
    rpy = np.radians(np.stack([0 * i, 90 * i / 316, -90 * i / 316], axis=1))
    return pose_to_matrix(np.concatenate([xyz, rpy], axis=1))


def follow(robot, branches, b):
    """Branch b along the path, joints 4 and 6 unwrapped sample by sample."""
    q = branches.q[:, b].copy()
    for k in range(1, len(q)):
        q[k] = robot.nearest_turns(q[k], q[k - 1])
    return q


def test_front_up_flip_follows_the_whole_lemniscate_within_limits(sr4c, lemniscate):
    branches = sr4c.ik_branches(lemniscate)
    assert branches.reachable.all() and not branches.singular.any()
    b = BRANCH_LABELS.index("front up flip")
    q = follow(sr4c, branches, b)
    assert sr4c.limits.within(q).all()
    assert np.degrees(np.abs(np.diff(q, axis=0))).max() < 1.0  # smooth: < 1 deg per vertex
    # Joint 5 passes through zero here, which is not singular for the SR4C (theta5 = q5 - 90 deg).
    assert q[:, 4].min() < 0 < q[:, 4].max()
    assert np.abs(np.sin(q[:, 4] + sr4c.dh[4, 3])).min() > 0.5
    np.testing.assert_allclose(sr4c.fk(q), lemniscate, atol=1e-12)


def test_back_branches_wrap_joint_1_at_its_limit(sr4c, lemniscate):
    """Table 2's rows use the back shoulder (P1 = back up flip), but held along the path joint 1
    crosses +-180 deg, its limit: the window wraps there and the planner sees a 2 pi step."""
    branches = sr4c.ik_branches(lemniscate)
    for label in ("back up noflip", "back up flip", "back down noflip", "back down flip"):
        q = follow(sr4c, branches, BRANCH_LABELS.index(label))
        jumps = np.abs(np.diff(q[:, 0]))
        wraps = jumps > np.pi  # the 2 pi wrap of joint 1 at +-180 deg
        assert 1 <= wraps.sum() <= 2
        assert jumps[~wraps].max() < np.radians(5)  # smooth everywhere else
