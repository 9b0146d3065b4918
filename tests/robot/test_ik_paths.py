"""Holding one IK branch along the paper's lemniscate (what the planner does with ik_branches)."""

import numpy as np
import pytest

from controller.motion.rotations import pose_to_matrix
from controller.robot import BRANCH_LABELS


@pytest.fixture(scope="module")
def lemniscate():
    """The 316 vertices of docs/robot.md's lemniscate with its orientation ramp, (316, 4, 4) m."""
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
    branches = sr4c.ik_all(lemniscate)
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
    branches = sr4c.ik_all(lemniscate)
    for label in ("back up noflip", "back up flip", "back down noflip", "back down flip"):
        q = follow(sr4c, branches, BRANCH_LABELS.index(label))
        jumps = np.abs(np.diff(q[:, 0]))
        wraps = jumps > np.pi  # the 2 pi wrap of joint 1 at +-180 deg
        assert 1 <= wraps.sum() <= 2
        assert jumps[~wraps].max() < np.radians(5)  # smooth everywhere else


def test_a_joint_path_through_the_wrist_singularity_changes_wrist_branch(sr4c):
    """q5 sweeping through 90 deg (theta5 through 0): the physical path leaves branch flip and
    continues in noflip (shoulder and elbow kept); at the crossing both branches coincide."""
    t = np.linspace(-1.0, 1.0, 201)[:, None]
    q0 = np.radians([15.0, -20.0, 40.0, 30.0, 90.0, -60.0])
    path = q0 + t * np.radians([2.0, 1.0, -1.0, 3.0, 10.0, 2.0])
    branches = sr4c.ik_all(sr4c.fk(path), q_ref=path)
    gap = np.abs(sr4c.nearest_turns(branches.q, path[:, None, :]) - path[:, None, :]).max(axis=2)
    holder = gap.argmin(axis=1)
    before, after = holder[:100], holder[101:]
    assert len(set(before)) == 1 and len(set(after)) == 1
    b0, b1 = int(before[0]), int(after[0])
    assert BRANCH_LABELS[b0].endswith(" flip") and BRANCH_LABELS[b1] == BRANCH_LABELS[b0].replace(" flip", " noflip")
    assert gap[np.arange(201), holder].max() < 1e-6
    mid = branches.q[100]  # exactly singular: joint 4 kept from q_ref in both wrist branches
    assert branches.singular_wrist[100, b0] and branches.singular_wrist[100, b1]
    np.testing.assert_allclose(sr4c.nearest_turns(mid[b0], path[100]), sr4c.nearest_turns(mid[b1], path[100]), atol=1e-9)


def _hard_poses(robot, q):
    """FK of joints q (N, 6), with the first ten wrist-singular, the next five with the wrist
    centre on joint 1's axis and the next five out of reach, (N, 4, 4)."""
    q = q.copy()
    q[:10, 4] = -robot.dh[4, 3]
    T = robot.fk(q)
    P = T[10:15]
    centre = P[:, :3, 3] - robot.dh[5, 2] * P[:, :3, 2]
    P[:, :2, 3] -= centre[:, :2]
    T[15:20, :3, 3] *= 10.0
    return T


@pytest.mark.parametrize("name", ["sr4c", "kr6_r700", "tx2_60", "ur5e"])
def test_a_branch_solved_alone_is_exactly_its_column_of_the_eight(name):
    """What the planner's sampling asks (one branch) is bit for bit what all eight give, at
    singular, on-axis, unreachable and window-edge poses too."""
    from controller.robot import load_robot
    robot = load_robot(name)
    rng = np.random.default_rng(27)
    q = rng.uniform(robot.limits.lower, robot.limits.upper, size=(600, 6))
    T = _hard_poses(robot, q)
    for q_ref in (None, q[0], q + 0.1):
        every = robot.ik_all(T, q_ref=q_ref)
        for b in range(8):
            one = robot.ik_all(T, q_ref=q_ref, branch=b)
            assert one.q.shape == (600, 1, 6) and one.reachable.shape == (600, 1)
            np.testing.assert_array_equal(one.q[:, 0], every.q[:, b], err_msg=f"branch {b}")
            for flag in ("reachable", "singular_wrist", "singular_elbow", "singular_shoulder"):
                np.testing.assert_array_equal(getattr(one, flag)[:, 0], getattr(every, flag)[:, b])
    assert robot.ik_all(T[0], branch=3).q.shape == (1, 6)
    with pytest.raises(ValueError, match="0..7"):
        robot.ik_all(T, branch=8)


def _follow_every_branch(robot, poses, b, q_ref):
    """Branch b sample by sample through all eight: where its own step is above 0.3 rad (summed
    over the joints) it goes on in the branch nearest its last sample: branch indices (N,),
    joints (N, 6) and reachability (N,)."""
    sol = robot.ik_all(poses, q_ref=q_ref)
    every = sol.q
    out = [b]
    for k in range(len(poses) - 1):
        step = np.abs((every[k + 1] - every[k, out[-1]] + np.pi) % (2 * np.pi) - np.pi).sum(axis=1)
        out.append(int(np.argmin(step)) if step[out[-1]] > 0.3 else out[-1])
    rows = np.arange(len(poses))
    return np.array(out), every[rows, out], sol.reachable[rows, out]


def test_the_sampling_track_through_the_wrist_singularity_follows_every_branch(sr4c):
    """The planner samples one branch and solves every branch only where a step is large: from
    each start branch, the same branch changes and joints as following all eight throughout."""
    from controller.planner.follow import track_one
    t = np.linspace(-1.0, 1.0, 2001)[:, None]
    q0 = np.radians([15.0, -20.0, 40.0, 30.0, 90.0, -60.0])
    poses = sr4c.fk(q0 + t * np.radians([2.0, 1.0, -1.0, 3.0, 10.0, 2.0]))
    changed = 0
    for b in range(8):
        q, reachable, branch = track_one(sr4c, poses, b, q_ref=q0)
        want, q_want, reach_want = _follow_every_branch(sr4c, poses, b, q0)
        np.testing.assert_array_equal(branch, want)
        np.testing.assert_allclose(sr4c.nearest_turns(q, q_want), q_want, atol=1e-12)
        np.testing.assert_array_equal(reachable, reach_want)
        changed += int(np.any(branch != b))
    assert changed >= 2                  # tracks meet at the singularity and go on in another
