"""Helpers of the planner tests: targets relative to a start, limit and arrival checks."""

from __future__ import annotations

import numpy as np

from controller.motion.rotations import pose_to_matrix, rotation_angle
from controller.planner import CartesianTarget


def cart(robot, q_ref, dx=0.0, dy=0.0, dz=0.0, drpy=(0.0, 0.0, 0.0), name=""):
    """A Cartesian target offset from the TCP pose of joints q_ref: mm and deg offsets."""
    T0 = robot.fk(q_ref)
    d = np.array([dx, dy, dz]) * 1e-3
    R = pose_to_matrix(np.array([0, 0, 0, *np.radians(drpy)]))[:3, :3]
    T = np.eye(4)
    T[:3, :3] = T0[:3, :3] @ R
    T[:3, 3] = T0[:3, 3] + d
    return CartesianTarget(T, name=name)


def assert_within_limits(traj, robot, tcp_cap=None, rel=1e-9):
    """Every sample within position, velocity and acceleration limits (and the TCP cap)."""
    lim = robot.limits
    q = traj.q
    assert np.all(q >= lim.lower - 1e-9) and np.all(q <= lim.upper + 1e-9), "position limit"
    v = np.max(np.abs(traj.qd) / lim.velocity)
    a = np.max(np.abs(traj.qdd) / lim.acceleration)
    assert v <= 1 + rel, f"joint velocity at {v:.4f} of its limit"
    assert a <= 1 + rel, f"joint acceleration at {a:.4f} of its limit"
    if len(traj) < 2:
        return
    # the derivatives are what the samples say: recompute independently
    h = traj.period
    qd = np.diff(q, axis=0) / h
    assert np.max(np.abs(qd) / lim.velocity) <= 1 + 1e-6
    if tcp_cap is not None:
        speed = np.linalg.norm(np.diff(traj.tcp[:, :3, 3], axis=0), axis=1) / h
        assert speed.max() <= tcp_cap * (1 + 1e-9), f"TCP speed {speed.max():.6f} > {tcp_cap}"


def assert_at(traj, robot, T, tol=1e-6):
    """The last sample is at pose T (position <= tol m, orientation <= tol rad)."""
    Tq = robot.fk(traj.q[-1])
    assert np.linalg.norm(Tq[:3, 3] - T[:3, 3]) <= tol
    assert float(rotation_angle(Tq[:3, :3], T[:3, :3])) <= tol
    assert np.max(np.abs(traj.qd[-1])) < 1e-2, "the move ends at rest"
