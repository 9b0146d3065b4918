"""The joint torques a planned trajectory needs, as a share of what the drives can give.

For every sample the inverse dynamics of the planned motion (with each move's payload) plus the
model's friction (:mod:`controller.robot.dynamics`), divided by the joint's peak torque (the
drive's peak motor torque through its gear). The planner keeps every share at most 1: where a
stretch of a move would need more, it is slowed (:class:`TorqueCheck` gives the time-scale factor
per sample, used like the velocity and acceleration excess of
:mod:`controller.planner.checks`); where even a standstill needs more (gravity alone), or no
speed is low enough, the move is refused with :func:`torque_error`. The peak of each joint over
each move (:func:`torque_peaks`) is what ``controller plan`` and the experiment's metrics print.

Why a time-scale factor: a path followed ``k`` times slower has ``qd / k`` and ``qdd / k**2``, so
``tau(k) = g(q) + (tau - g(q)) / k**2 + friction(qd / k)``: the inertial and velocity terms
fall with ``k**2``, the viscous friction with ``k``, gravity stays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from controller.errors import PlanningError
from controller.motion.rows import row_max
from controller.robot.dynamics import (NO_PAYLOAD, ArmDynamics, Payload, friction_torque,
                                       gravity_torque, inverse_dynamics)

MAX_SLOWDOWN = 100.0
"""Largest time-scale factor the torque re-timing asks for (1 % of the speed); a stretch that
needs more is refused, as one where gravity alone exceeds a joint's peak torque."""
_BISECTIONS = 30      # halvings of log(k) in [0, log(MAX_SLOWDOWN)]: k to 1.5e-8 relative


@dataclass(frozen=True)
class TorqueSlowdown:
    """A move the planner slowed because a joint would have needed more than its peak torque.

    ``move`` indexes the trajectory's ``labels`` / ``sources``; ``speed`` the fraction (0, 1) of
    the speed it would have had (the slowest stretch of the move); ``joint`` the 0-based joint
    whose torque set it; ``share`` that joint's need before the slow-down (> 1).
    """

    move: int
    speed: float
    joint: int
    share: float

    def shifted(self, offset: int) -> "TorqueSlowdown":
        """The same, for a trajectory whose moves start ``offset`` later."""
        return replace(self, move=self.move + offset)

    def describe(self, labels, joint_names) -> str:
        """``"MOVL P3 slowed to 62 % for torque on J2 (needed 161 %)"``."""
        label = labels[self.move] if self.move < len(labels) else f"move {self.move + 1}"
        return (f"{label} slowed to {100 * self.speed:.0f} % for torque on "
                f"{joint_names[self.joint]} (needed {100 * self.share:.0f} % of its peak torque)")


@dataclass(frozen=True)
class TorqueExcess:
    """Per sample, how much slower the motion must be for its torques, and what it needs now.

    ``factor`` (N,): time-scale factor (> 1: slow down that much; <= 1: within, then it is the
    largest share itself); ``share`` (N, 6): |tau| / peak torque now; ``joint`` (N,) the joint
    with the largest share; ``infeasible`` (N,) True where no slow-down up to
    :data:`MAX_SLOWDOWN` helps; ``gravity`` (N, 6) the share gravity alone takes (0 where the
    share is within, only computed where it is not).
    """

    factor: np.ndarray
    share: np.ndarray
    joint: np.ndarray
    infeasible: np.ndarray
    gravity: np.ndarray


class TorqueCheck:
    """The torque limits of one robot and its dynamics per payload (built on first use).

    Each call uses its own Pinocchio data, so one instance may serve several threads.
    """

    def __init__(self, robot):
        self.robot = robot
        self.limit = np.array([j.drive.peak_torque * j.gear_ratio for j in robot.joints])
        self._base: ArmDynamics | None = None
        self._models: dict[tuple, ArmDynamics] = {}

    def dynamics(self, payload: Payload | None) -> ArmDynamics:
        """The arm with ``payload`` (None: an empty flange), with a fresh data workspace."""
        payload = payload or NO_PAYLOAD
        key = (payload.mass, tuple(payload.cog), tuple(payload.inertia.ravel()))
        dyn = self._models.get(key)
        if dyn is None:
            if self._base is None:
                self._base = ArmDynamics.of_robot(self.robot)
            dyn = self._base.with_payload(payload) if payload else self._base
            if len(self._models) < 64:               # a program's handful of LOADs
                self._models[key] = dyn
        return replace(dyn, data=dyn.model.createData())

    def torque(self, dyn: ArmDynamics, q, qd, qdd) -> np.ndarray:
        """Joint torques (N, 6) [N m] the drives must give: rigid body plus friction."""
        tau = inverse_dynamics(dyn, q, qd, qdd)
        return tau + friction_torque(qd, dyn.viscous, dyn.coulomb, dyn.efficiency, tau)

    def shares(self, q, qd, qdd, payload: Payload | None) -> np.ndarray:
        """|tau| / peak torque (N, 6) of samples q, qd, qdd (N, 6) [rad, rad/s, rad/s^2]."""
        return np.abs(self.torque(self.dynamics(payload), q, qd, qdd)) / self.limit

    def excess(self, q, qd, qdd, payload: Payload | None) -> TorqueExcess:
        """The time-scale factor per sample (see the module docstring) and the shares now."""
        dyn = self.dynamics(payload)
        q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
        rb = inverse_dynamics(dyn, q, qd, qdd)
        share = np.abs(rb + friction_torque(qd, dyn.viscous, dyn.coulomb, dyn.efficiency, rb)) \
            / self.limit
        peak = row_max(share)
        factor = peak.copy()
        gravity = np.zeros_like(share)
        infeasible = np.zeros(peak.shape[0], dtype=bool)
        bad = np.flatnonzero(peak > 1.0)
        if bad.size:
            g = gravity_torque(dyn, q[bad]).reshape(-1, 6)
            gravity[bad] = np.abs(g) / self.limit
            k = self._slowdown(dyn, g, rb[bad] - g, qd[bad])
            infeasible[bad] = ~np.isfinite(k)
            factor[bad] = k
        return TorqueExcess(factor=factor, share=share, joint=np.argmax(share, axis=1),
                            infeasible=infeasible, gravity=gravity)

    def excess_of(self, traj, payloads) -> TorqueExcess:
        """:meth:`excess` of every sample of ``traj``, each with the payload of its move
        (``payloads[traj.move[k]]``; None or a missing entry: an empty flange)."""
        if len(traj) and payloads and len({id(p) for p in payloads}) == 1 \
                and 0 <= traj.move.min() and traj.move.max() < len(payloads):
            return self.excess(traj.q, traj.qd, traj.qdd, payloads[0])   # one load throughout
        moves = np.unique(traj.move)
        if moves.size == 1 or len({id(_at(payloads, m)) for m in moves}) == 1:
            return self.excess(traj.q, traj.qd, traj.qdd, _at(payloads, int(moves[0])))
        parts = [(np.flatnonzero(traj.move == m), self.excess(
            traj.q[traj.move == m], traj.qd[traj.move == m], traj.qdd[traj.move == m],
            _at(payloads, int(m)))) for m in moves]
        n = len(traj)
        out = TorqueExcess(factor=np.empty(n), share=np.empty((n, 6)), joint=np.empty(n, dtype=int),
                           infeasible=np.empty(n, dtype=bool), gravity=np.empty((n, 6)))
        for rows, e in parts:
            for name in ("factor", "share", "joint", "infeasible", "gravity"):
                getattr(out, name)[rows] = getattr(e, name)
        return out

    def _slowdown(self, dyn: ArmDynamics, g, d, qd) -> np.ndarray:
        """Smallest k in (1, MAX_SLOWDOWN] (M,) at which ``g + d / k^2`` plus the friction at
        ``qd / k`` is within every joint's peak (bisection on log k); inf where none is."""
        def peak_at(k):
            rb = g + d / (k * k)[:, None]
            v = qd / k[:, None]
            tau = rb + friction_torque(v, dyn.viscous, dyn.coulomb, dyn.efficiency, rb)
            return row_max(np.abs(tau) / self.limit)

        m = g.shape[0]
        lo = np.zeros(m)                                  # log k known too small
        hi = np.full(m, math.log(MAX_SLOWDOWN))
        ok = peak_at(np.exp(hi)) <= 1.0
        for _ in range(_BISECTIONS):
            mid = 0.5 * (lo + hi)
            within = peak_at(np.exp(mid)) <= 1.0
            hi = np.where(within, mid, hi)
            lo = np.where(within, lo, mid)
        return np.where(ok, np.exp(hi), np.inf)


def _at(payloads, m: int):
    return payloads[m] if payloads is not None and 0 <= m < len(payloads) else None


def torque_error(excess: TorqueExcess, k: int, label: str, source, robot,
                 where: str = "", position=None, fraction: float | None = None,
                 attempts: int | None = None) -> PlanningError:
    """The PlanningError of sample ``k`` that no slow-down brings within a joint's peak torque
    (or, with ``attempts``, that so many re-timings did not)."""
    over = np.flatnonzero(excess.share[k] > 1.0)
    j = int(over[np.argmax(excess.gravity[k, over])]) if over.size else int(excess.joint[k])
    name = robot.joint_names[j]
    need = 100 * float(excess.share[k, j])
    grav = 100 * float(excess.gravity[k, j])
    at = f" {where}" if where else ""
    if excess.gravity[k, j] >= 1.0:
        msg = (f"{name} would need {need:.0f} % of its peak torque{at}, and gravity alone takes "
               f"{grav:.0f} % there: no speed is slow enough; lighten the LOAD or keep the "
               f"load closer to the base on this move")
    elif attempts is not None:
        msg = (f"{name} would still need {need:.0f} % of its peak torque{at} after {attempts} "
               f"slow-downs; lower V= / VJ= or ACC= on this move, or lighten the LOAD")
    else:
        msg = (f"{name} would need {need:.0f} % of its peak torque{at} (gravity alone "
               f"{grav:.0f} %) and still more than 100 % at {100 / MAX_SLOWDOWN:g} % of the "
               f"speed (friction); lighten the LOAD or change the path")
    return PlanningError(msg, reason="torque", move=label, source=source, position=position,
                         fraction=fraction, joint=j + 1)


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


def torque_peaks(robot, traj, payloads=None, check: TorqueCheck | None = None) -> TorquePeaks:
    """The peaks of a planned :class:`~controller.planner.trajectory.Trajectory`.

    Parameters
    ----------
    robot : RobotModel
    traj : Trajectory
        ``q`` [rad], ``qd`` [rad/s], ``qdd`` [rad/s^2] (N, 6), ``move`` (N,) move index.
    payloads : sequence of Payload or None, optional
        One per move (None entries and a missing list: no payload).
    check : TorqueCheck, optional
        The robot's (its dynamics are reused); a new one by default.
    """
    check = check or TorqueCheck(robot)
    n_moves = max(len(traj.labels), int(traj.move.max()) + 1 if len(traj.move) else 0)
    share = np.zeros((n_moves, 6))
    for m in range(n_moves):
        rows = np.flatnonzero(traj.move == m)
        if not len(rows):
            continue
        payload = payloads[m] if payloads is not None and m < len(payloads) else None
        share[m] = check.shares(traj.q[rows], traj.qd[rows], traj.qdd[rows], payload).max(axis=0)
    labels = tuple(traj.labels) + ("",) * (n_moves - len(traj.labels))
    overall = share.max(axis=0) if n_moves else np.zeros(6)
    return TorquePeaks(share=share, labels=labels, overall=overall)
