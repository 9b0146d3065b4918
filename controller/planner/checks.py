"""Joint samples → a :class:`Trajectory`, and by how much its samples exceed the limits.

MOVJ and Cartesian groups, and the joint-space overlap at a MOVJ corner, measure their samples
the same way. Slowing a motion down by a factor f divides velocities by f, accelerations by f²
and jerks by f³, so the per-sample factor ``max(v/v_max, sqrt(a/a_max), cbrt(j/j_max))`` (and
TCP speed / cap) says how much slower the motion must be there (<= 1: within the limits). The
joint torques a sample needs (with its move's payload) give such a factor too
(:meth:`SampleChecks.torque`, :mod:`controller.planner.torque`): it is 1 or less where every
joint needs at most its peak torque, and then leaves the motion as it is.
"""

from __future__ import annotations

import numpy as np

from controller.motion.rows import row_max
from controller.planner.trajectory import Trajectory, derivatives
from controller.robot import JointLimits, RobotModel

T1_SPEED = 0.250
"""TCP speed cap in the T1 (reduced speed) mode [m/s]."""
MIN_SPEED = 1e-3
"""Below this TCP speed [m/s] a path is not followed but refused as singular."""


def joint_outside(limits: JointLimits, q: np.ndarray, tol: float) -> int | None:
    """The first joint (0-based) of ``q`` (6,) [rad] outside its position limits by more than
    ``tol`` [rad], or None when every joint is within."""
    if limits.within(q, tol=tol):
        return None
    return int(np.argmax((q < limits.lower - tol) | (q > limits.upper + tol)))


class SampleChecks:
    """Builds trajectories of one robot at one period and measures them against its limits."""

    def __init__(self, robot: RobotModel, period: float):
        self.robot = robot
        self.period = float(period)
        self.lim = robot.limits
        self._torque = None

    @property
    def torque(self):
        """The robot's :class:`~controller.planner.torque.TorqueCheck` (Pinocchio is loaded on
        the first plan, not on import)."""
        if self._torque is None:
            from controller.planner.torque import TorqueCheck
            self._torque = TorqueCheck(self.robot)
        return self._torque

    def trajectory(self, t, q, tool, move, reqs, labels, poses=None) -> Trajectory:
        """The Trajectory of joint samples ``q`` (N, 6) at times ``t`` (N,), with their
        finite-difference derivatives; ``move`` (N,) indexes ``reqs`` / ``labels``."""
        qd, qdd, jerk = derivatives(q, self.period)
        # the commanded poses where known (the IK solves them to ~1e-12 m), else FK
        tcp = self.robot.fk(q, tool) if poses is None else poses
        return Trajectory(t=np.asarray(t, dtype=float), q=q, qd=qd, qdd=qdd, jerk=jerk, tcp=tcp,
                          move=np.asarray(move, dtype=int), sources=tuple(r.source for r in reqs),
                          labels=tuple(labels), period=self.period,
                          stops=np.array([0, len(t) - 1]))

    def standstill(self, q: np.ndarray, tool, reqs, labels) -> Trajectory:
        """One sample at joints ``q`` (6,): a move (or a program) with nothing to do."""
        return self.trajectory(np.zeros(1), np.asarray(q, dtype=float)[None, :].copy(), tool,
                               np.zeros(1, dtype=int), reqs, labels)

    def excess_per_sample(self, traj: Trajectory, tcp_cap: float | None,
                          jerk: bool = False) -> np.ndarray:
        """Per sample (N,), the time-scale factor by which the motion exceeds its limits there
        (velocity, acceleration, with ``jerk`` also jerk, and the TCP speed cap if given)."""
        rv = row_max(np.abs(traj.qd) / self.lim.velocity)
        ra = np.sqrt(row_max(np.abs(traj.qdd) / self.lim.acceleration))
        ratio = np.maximum(rv, ra)
        if jerk:
            ratio = np.maximum(ratio, np.cbrt(row_max(np.abs(traj.jerk) / self.lim.jerk)))
        if tcp_cap is not None:
            ratio = np.maximum(ratio, traj.tcp_speed / tcp_cap)
        return ratio

    def excess(self, traj: Trajectory, tcp_cap: float | None) -> float:
        """The largest factor of :meth:`excess_per_sample` (jerk included)."""
        return float(np.max(self.excess_per_sample(traj, tcp_cap, jerk=True)))

    def for_overlap(self, t1: bool, payloads=()):
        """The ``excess(traj, cap)`` that :func:`~controller.planner.overlap.overlap` asks for:
        velocity and acceleration (and the T1 cap; the superposed jerks may add up), and the
        torques with each of ``payloads`` (the loads of the two moves that meet)."""
        cap = T1_SPEED if t1 else None

        def excess(traj, _cap=None):
            ratio = self.excess_per_sample(traj, cap, jerk=False)
            for payload in payloads:
                e = self.torque.excess(traj.q, traj.qd, traj.qdd, payload)
                ratio = np.maximum(ratio, np.where(e.infeasible, np.inf, e.factor))
            return ratio
        return excess
