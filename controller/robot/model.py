"""RobotModel: one arm as the rest of the controller sees it (limits, kinematics)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from controller.robot.description import N_JOINTS, RobotDescription, load_description


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits as (6,) arrays: rad, rad/s, rad/s^2, rad/s^3."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray

    def within(self, q: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """True where every joint of ``q`` (6,) or (N, 6) is inside its position limits."""
        q = np.asarray(q, dtype=float)
        return np.all((q >= self.lower - tol) & (q <= self.upper + tol), axis=-1)


def dh_transforms(dh: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Link transforms of standard DH rows (Formula 55).

    Parameters
    ----------
    dh : ndarray, shape (6, 4)
        ``a, alpha, d, offset`` per joint [m, rad].
    q : ndarray, shape (N, 6)
        Joint values [rad].

    Returns
    -------
    ndarray, shape (N, 6, 4, 4)
        ``T_{i-1,i}`` for each joint.
    """
    a, alpha, d, offset = dh.T
    theta = q + offset
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    T = np.zeros(q.shape + (4, 4))
    T[..., 0, 0] = ct
    T[..., 0, 1] = -st * ca
    T[..., 0, 2] = st * sa
    T[..., 0, 3] = a * ct
    T[..., 1, 0] = st
    T[..., 1, 1] = ct * ca
    T[..., 1, 2] = -ct * sa
    T[..., 1, 3] = a * st
    T[..., 2, 1] = sa
    T[..., 2, 2] = ca
    T[..., 2, 3] = d
    T[..., 3, 3] = 1.0
    return T


class RobotModel:
    """A six-axis arm: its description, limits and kinematics (SI units throughout).

    Build one with :func:`controller.robot.load_robot`.
    """

    def __init__(self, description: RobotDescription):
        self.description = description
        self.name = description.name
        self.n_joints = N_JOINTS
        self.dh = description.dh
        self.joints = description.joints
        self.joint_names = tuple(j.name for j in description.joints)
        self.limits = JointLimits(
            lower=np.array([j.lower for j in self.joints]),
            upper=np.array([j.upper for j in self.joints]),
            velocity=np.array([j.max_velocity for j in self.joints]),
            acceleration=np.array([j.max_acceleration for j in self.joints]),
            jerk=np.array([j.max_jerk for j in self.joints]),
        )
        self.home = description.home.copy()
        self.flange2tcp = description.flange2tcp.copy()
        self.world2base = description.world2base.copy()

    def _as_joints(self, q: np.ndarray) -> tuple[np.ndarray, bool]:
        q = np.asarray(q, dtype=float)
        if q.shape == (N_JOINTS,):
            return q[None, :], True
        if q.ndim == 2 and q.shape[1] == N_JOINTS:
            return q, False
        raise ValueError(f"q must have shape (6,) or (N, 6), got {q.shape}")

    def fk(self, q: np.ndarray, tool: np.ndarray | None = None) -> np.ndarray:
        """World pose of the TCP.

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            Joint values [rad].
        tool : ndarray, shape (4, 4), optional
            Flange-to-TCP transform; the robot file's tool by default.

        Returns
        -------
        ndarray, shape (4, 4) or (N, 4, 4)
            ``world2tcp`` in metres.
        """
        qs, single = self._as_joints(q)
        links = dh_transforms(self.dh, qs)
        T = np.broadcast_to(self.world2base, (qs.shape[0], 4, 4)).copy()
        for i in range(N_JOINTS):
            T = T @ links[:, i]
        T = T @ (self.flange2tcp if tool is None else tool)
        return T[0] if single else T


def load_robot(name_or_path: str | Path = "sr4c") -> RobotModel:
    """Load a shipped robot by name (``"sr4c"``) or a robot file by path; see robots/sr4c.yaml."""
    return RobotModel(load_description(name_or_path))
