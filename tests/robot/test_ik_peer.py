"""Cross-check against an independent closed form: py-opw-kinematics (Rust, OPW parameters)."""

import numpy as np
import py_opw_kinematics as opw  # in the test extra
import pytest
from scipy.spatial.transform import RigidTransform  # py-opw's pose type

# The SR4C in OPW terms (also used by tests/benchmarks/bench_ik.py), found by matching FK.
OPW_OFFSETS = (0.0, 0.0, -np.pi / 2, 0.0, -np.pi / 2, np.pi / 2)
OPW_FLIPS = (False, True, True, False, True, False)


@pytest.fixture(scope="module")
def peer(sr4c):
    a, _, d, _ = sr4c.dh.T
    model = opw.KinematicModel(a1=a[0], a2=-a[2], b=0.0, c1=d[0], c2=a[1], c3=d[3], c4=d[5],
                               offsets=OPW_OFFSETS, flip_axes=OPW_FLIPS)
    return opw.Robot(model, degrees=False)


def test_peer_fk_is_ours(sr4c, peer, random_joints):
    q = random_joints[:500]
    theirs = peer.batch_forward(q).as_matrix()
    np.testing.assert_allclose(theirs, sr4c.fk(q), atol=1e-12)


def test_our_eight_branches_are_the_peers(sr4c, peer, random_joints):
    T = sr4c.fk(random_joints[:3000])
    theirs = peer.reach(RigidTransform.from_matrix(T)).joints  # (N, 8, 6), NaN where none
    ours = sr4c.ik_all(T)
    exists = ~np.isnan(theirs).any(axis=2)
    np.testing.assert_array_equal(exists.sum(axis=1), ours.reachable.sum(axis=1))
    diff = (ours.q[:, None, :, :] - theirs[:, :, None, :] + np.pi) % (2 * np.pi) - np.pi
    gap = np.abs(diff).max(axis=3).min(axis=2)  # each peer branch against our nearest
    assert gap[exists].max() < 1e-8


# --- every OPW arm of the library against the peer; the UR arm against a numeric solve --------

OPW_ARMS = ["sr4c", "kr6_r700", "irb120", "irb2400_10", "lrmate200id7l", "gp8", "tx2_60"]


def peer_of(robot):
    """py-opw-kinematics built from the OPW parameters our model read off the arm's DH rows
    (its joint map is t = sign q - offset, ours t = sign q + offset)."""
    p = robot.closed_form.params
    model = opw.KinematicModel(a1=p.a1, a2=p.a2, b=p.b, c1=p.c1, c2=p.c2, c3=p.c3, c4=p.c4,
                               offsets=tuple(-o for o in p.offsets),
                               flip_axes=tuple(bool(s < 0) for s in p.signs))
    return opw.Robot(model, degrees=False)


def angle_gap(a, b):
    return np.abs((a - b + np.pi) % (2 * np.pi) - np.pi)


@pytest.mark.parametrize("key", OPW_ARMS)
def test_every_branch_agrees_with_py_opw_kinematics(key):
    from controller.robot import load_robot

    robot = load_robot(key)
    peer_robot = peer_of(robot)
    q = np.random.default_rng(2000).uniform(robot.limits.lower, robot.limits.upper, size=(2000, 6))
    T = robot.fk(q)
    np.testing.assert_allclose(peer_robot.batch_forward(q).as_matrix(), T, atol=1e-12)
    theirs = peer_robot.reach(RigidTransform.from_matrix(T)).joints       # (N, 8, 6), NaN: none
    ours = robot.ik_all(T)
    exists = ~np.isnan(theirs).any(axis=2)
    np.testing.assert_array_equal(exists.sum(axis=1), ours.reachable.sum(axis=1))
    gap = angle_gap(ours.q[:, None, :, :], theirs[:, :, None, :]).max(axis=3).min(axis=2)
    # Near a singularity (|sin| of the wrist or elbow angle, or the shoulder distance, under
    # 1e-6) the pose pins the joints only to ~1e-16 / distance; elsewhere 1e-9 rad.
    tight = robot.ik_all(T, wrist_tol=1e-6, elbow_tol=1e-6, shoulder_tol=1e-6)
    regular = ~(tight.singular & tight.reachable).any(axis=1)
    assert regular.sum() >= 1990
    assert gap[exists & regular[:, None]].max() <= 1e-9
    assert gap[exists].max() <= 1e-6


def newton_batch(robot, T, q0, iterations=8):
    """A numeric IK of N poses at once: Newton steps (capped at 0.1 rad) on the geometric
    Jacobian (world axes; equal to Pinocchio's, tests/robot/test_pinocchio_urdf.py) from starts
    ``q0`` (N, 6). Returns the joints and the last pose error (N,) [m, rad]."""
    from scipy.spatial.transform import Rotation

    def error(q):
        F = robot.fk(q)
        e = np.empty((len(q), 6))
        e[:, :3] = T[:, :3, 3] - F[:, :3, 3]
        e[:, 3:] = Rotation.from_matrix(T[:, :3, :3] @ np.swapaxes(F[:, :3, :3], 1, 2)).as_rotvec()
        return e

    q = q0.copy()
    for _ in range(iterations):
        step = np.linalg.solve(robot.jacobian(q), error(q)[:, :, None])[:, :, 0]
        size = np.abs(step).max(axis=1, keepdims=True)
        q += step * np.minimum(1.0, 0.1 / np.maximum(size, 1e-300))
    return q, np.abs(error(q)).max(axis=1)


def test_every_ur_branch_agrees_with_a_numeric_solve():
    from controller.robot import load_robot

    robot = load_robot("ur5e")
    rng = np.random.default_rng(2000)
    q = rng.uniform(robot.limits.lower, robot.limits.upper, size=(2000, 6))
    T = robot.fk(q)
    sol = robot.ik_all(T)
    tight = robot.ik_all(T, wrist_tol=1e-6, elbow_tol=1e-6, shoulder_tol=1e-6)
    n, k = np.nonzero(sol.reachable & ~tight.singular)
    assert len(n) >= 0.99 * sol.reachable.sum() and sol.reachable.sum() > 0.9 * 7 * 2000
    numeric, residual = newton_batch(robot, T[n], sol.q[n, k] + rng.normal(0.0, 1e-3, size=(len(n), 6)))
    assert residual.max() <= 1e-12
    # the numeric solution is one of the pose's closed-form branches (near an elbow singularity
    # the start may fall nearer the neighbouring branch than its own)
    gaps = angle_gap(numeric[:, None, :], sol.q[n]).max(axis=2)
    gaps[~sol.reachable[n]] = np.inf
    assert gaps.min(axis=1).max() <= 1e-9
    assert (np.argmin(gaps, axis=1) == k).mean() >= 0.99
