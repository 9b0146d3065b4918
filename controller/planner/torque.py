"""The joint torques a planned trajectory needs, as a share of what the drives can give.

For every sample the inverse dynamics of the planned motion (with each move's payload) plus the
model's friction (:mod:`controller.robot.dynamics`), divided by the joint's peak torque (the
drive's peak motor torque through its gear); the peak of each joint over each move is what
``controller plan`` prints. A share above 1 means the drive would saturate there: the move is
too fast for that load (the planner does not yet slow such stretches down by itself; lower V= /
VJ= / ACC= on that move).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller.robot.dynamics import NO_PAYLOAD, ArmDynamics, friction_torque, inverse_dynamics


@dataclass(frozen=True)
class TorquePeaks:
    """Per move (one row per planned instruction) the peak share of each joint's peak torque.

    Attributes
    ----------
    share : ndarray, shape (M, 6)
        max |tau| / peak joint torque over the move's samples (0 for a move without samples).
    labels : tuple of str, length M
        The moves' short texts (``"MOVL P3"``).
    overall : ndarray, shape (6,)
        The peak over the whole trajectory.
    """

    share: np.ndarray
    labels: tuple[str, ...]
    overall: np.ndarray

    def over(self) -> list[tuple[int, int, float]]:
        """``(move index, 0-based joint, share)`` of every move and joint above 100 %."""
        rows, cols = np.nonzero(self.share > 1.0)
        return [(int(r), int(c), float(self.share[r, c])) for r, c in zip(rows, cols)]


def torque_peaks(robot, traj, payloads=None) -> TorquePeaks:
    """The peaks of a planned :class:`~controller.planner.trajectory.Trajectory`.

    Parameters
    ----------
    robot : RobotModel
    traj : Trajectory
        ``q`` [rad], ``qd`` [rad/s], ``qdd`` [rad/s^2] (N, 6), ``move`` (N,) move index.
    payloads : sequence of Payload or None, optional
        One per move (None entries and a missing list: no payload).
    """
    limit = np.array([j.drive.peak_torque * j.gear_ratio for j in robot.joints])
    base = ArmDynamics.of_robot(robot)
    n_moves = max(len(traj.labels), int(traj.move.max()) + 1 if len(traj.move) else 0)
    share = np.zeros((n_moves, 6))
    cache: dict[int, ArmDynamics] = {}
    for m in range(n_moves):
        rows = np.flatnonzero(traj.move == m)
        if not len(rows):
            continue
        payload = (payloads[m] if payloads is not None and m < len(payloads) else None) or NO_PAYLOAD
        dyn = cache.setdefault(id(payload), base.with_payload(payload))
        tau = inverse_dynamics(dyn, traj.q[rows], traj.qd[rows], traj.qdd[rows])
        tau = tau + friction_torque(traj.qd[rows], dyn.viscous, dyn.coulomb, dyn.efficiency, tau)
        share[m] = np.abs(tau).max(axis=0) / limit
    labels = tuple(traj.labels) + ("",) * (n_moves - len(traj.labels))
    overall = share.max(axis=0) if n_moves else np.zeros(6)
    return TorquePeaks(share=share, labels=labels, overall=overall)
