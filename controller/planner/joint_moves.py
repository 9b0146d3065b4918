"""One MOVJ: its target joints (IK, CONF, look-ahead) and one S-curve in joint space.

The target of a Cartesian MOVJ is the IK solution within limits nearest the start (or the
point's ``q_hint``), restricted to its CONF branch when it has one; when a Cartesian group
follows, the first candidate from which that group can be followed wins. The motion is one
jerk-limited profile of the path parameter ``lambda`` in [0, 1] from rest to rest,
``q = q0 + lambda (q1 - q0)``, scaled so the slowest-allowed joint sets the pace, then slowed
as a whole until every sample is within the limits (and the T1 cap) and no joint needs more
than its peak torque with the move's payload (:mod:`controller.planner.torque`); a MOVJ that no
speed brings within a joint's peak torque is refused.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Callable

import numpy as np

from controller.errors import IKError, PlanningError
from controller.motion.scurve import plan_scurve
from controller.planner.checks import T1_SPEED, SampleChecks, joint_outside
from controller.planner.paths import label_of, tool_of
from controller.planner.requests import JointTarget, MoveJ
from controller.planner.torque import TorqueSlowdown, torque_error
from controller.planner.trajectory import Trajectory
from controller.robot import RobotModel

_ATTEMPTS = 8   # re-timings of one MOVJ (velocity, acceleration, jerk, TCP cap, torque)


class JointMoves:
    """Plans MOVJ requests for one robot.

    ``first_feasible(reqs, starts (K, 6)) -> (6,) | None`` picks the first start joints from
    which the Cartesian group ``reqs`` after the MOVJ can be followed (the look-ahead).
    """

    def __init__(self, robot: RobotModel, checks: SampleChecks,
                 first_feasible: Callable[[list, np.ndarray], np.ndarray | None]):
        self.robot = robot
        self.checks = checks
        self.lim = robot.limits
        self.first_feasible = first_feasible

    def plan(self, r: MoveJ, q0: np.ndarray, override: float, t1: bool,
             following: list) -> Trajectory:
        """The MOVJ ``r`` from joints q0 (6,); ``following`` is the Cartesian group after it."""
        tool = tool_of(self.robot, r)
        label = label_of(r)
        q1 = self.target(r, q0, tool, label, following)
        dq = q1 - q0
        dist = np.abs(dq)
        if np.all(dist < 1e-12):
            return self.checks.standstill(q0, tool, [r], [label])
        active = dist > 1e-12
        vf = r.velocity * override
        v = float(np.min(self.lim.velocity[active] * vf / dist[active]))
        a = float(np.min(self.lim.acceleration[active] * r.acceleration / dist[active]))
        jk = float(np.min(self.lim.jerk[active] * r.acceleration / dist[active]))
        if t1:
            lam = np.linspace(0.0, 1.0, 65)
            p = self.robot.fk(q0 + lam[:, None] * dq, tool)[:, :3, 3]
            dp = np.max(np.linalg.norm(np.diff(p, axis=0), axis=1)) * 64.0
            if dp > 0:
                v = min(v, 0.98 * T1_SPEED / dp)
        period = self.checks.period
        slowed = 1.0            # the part of the slow-down the torques asked for
        first = None            # (joint, share) of the first torque excess
        for attempt in range(_ATTEMPTS):
            prof = plan_scurve(1.0, v, a, jk)
            steps = max(1, int(math.ceil(prof.duration / period - 1e-9)))
            if steps * period > prof.duration * (1 + 1e-12):
                prof = prof.stretch(steps * period)
            t = np.arange(steps + 1) * period
            lam = np.clip(prof.sample(t)[0], 0.0, 1.0)
            lam[-1] = 1.0
            q = q0 + lam[:, None] * dq
            q[-1] = q1
            traj = self.checks.trajectory(t, q, tool, np.zeros(t.shape[0], dtype=int), [r],
                                          [label])
            over = self.checks.excess(traj, T1_SPEED if t1 else None)
            if over <= 1.0:                 # within the kinematic limits: now the torques
                torque = self.checks.torque.excess(traj.q, traj.qd, traj.qdd, r.payload)
                k = int(np.argmax(torque.factor))
                if torque.infeasible.any():
                    k = int(np.argmax(torque.infeasible))
                    raise self._torque_error(torque, k, r, label, tool, traj, float(lam[k]))
                if torque.factor[k] <= 1.0:
                    if first is None:
                        return traj
                    return replace(traj, slowed=(TorqueSlowdown(0, 1.0 / slowed, *first),))
                if attempt == _ATTEMPTS - 1:
                    raise self._torque_error(torque, k, r, label, tool, traj, float(lam[k]),
                                             _ATTEMPTS)
                if first is None:
                    j = int(torque.joint[k])
                    first = (j, float(np.max(torque.share[:, j])))
                over = float(torque.factor[k])
                slowed *= over * 1.02
            f = over * 1.02
            v, a, jk = v / f, a / f ** 2, jk / f ** 3
        return traj

    def _torque_error(self, torque, k: int, r: MoveJ, label: str, tool, traj, frac: float,
                      attempts: int | None = None):
        pos = self.robot.fk(traj.q[k], tool)[:3, 3]
        where = (f"at {frac * 100:.1f} % of the move, TCP ({pos[0] * 1e3:.2f}, "
                 f"{pos[1] * 1e3:.2f}, {pos[2] * 1e3:.2f}) mm")
        return torque_error(torque, k, label, r.source, self.robot, where, pos, frac, attempts)

    def target(self, r: MoveJ, q0: np.ndarray, tool: np.ndarray, label: str,
               following: list) -> np.ndarray:
        """The joints (6,) [rad] the MOVJ ends at."""
        tgt = r.target
        if isinstance(tgt, JointTarget):
            q1 = np.asarray(tgt.q, dtype=float)
            j = joint_outside(self.lim, q1, 1e-9)
            if j is not None:
                raise PlanningError(
                    f"target {tgt.name or ''} puts joint {j + 1} at {math.degrees(q1[j]):.3f} deg, "
                    f"outside [{math.degrees(self.lim.lower[j]):g}, "
                    f"{math.degrees(self.lim.upper[j]):g}] deg", reason="joint_limit",
                    move=label, source=r.source, joint=j + 1, fraction=1.0)
            return q1
        T = np.asarray(tgt.pose, dtype=float)
        near = q0 if tgt.q_hint is None else np.asarray(tgt.q_hint, dtype=float)
        cands = self.robot.ik_all(T, tool, q_ref=near).candidates
        ok = cands.valid[0]
        if tgt.config and ok.any():
            b = config_branch(tgt.config)
            if b is None:
                raise PlanningError(f"target {tgt.name or ''} has an unknown configuration "
                                    f"{tgt.config!r}; write three letters such as FUN",
                                    reason="invalid", move=label, source=r.source)
            ok = ok & (cands.branch == b)
            if not ok.any():
                raise PlanningError(
                    f"target {tgt.name or ''} cannot be reached in configuration {tgt.config} "
                    f"within the joint limits; teach it again or change CONF", reason="joint_limit",
                    move=label, source=r.source, position=T[:3, 3], fraction=1.0)
        valid = cands.q[0][ok]
        if valid.shape[0] == 0:
            try:
                self.robot.ik_nearest(T, near, tool=tool)
            except IKError as exc:
                raise PlanningError(f"target {tgt.name or ''} cannot be reached: {exc}",
                                    reason="unreachable" if exc.reason == "unreachable"
                                    else exc.reason, move=label, source=r.source,
                                    position=T[:3, 3], fraction=1.0, joint=exc.joint) from exc
        order = np.argsort(np.linalg.norm(valid - near, axis=1))
        valid = valid[order]
        if following:
            q1 = self.first_feasible(following, valid)
            if q1 is not None:
                return q1
        return valid[0]


def config_branch(code: str) -> int | None:
    """Branch index ``4 shoulder + 2 elbow + wrist`` of a CONF code such as ``"FUN"``."""
    code = code.strip().upper()
    if len(code) != 3 or code[0] not in "FB" or code[1] not in "UD" or code[2] not in "NF":
        return None
    return 4 * (code[0] == "B") + 2 * (code[1] == "D") + (code[2] == "F")
