"""RobotModel: one arm as the rest of the controller sees it (limits, kinematics)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import cached_property
from pathlib import Path

import numpy as np

from controller.errors import IKError, KinematicsError
from controller.motion.rotations import matrix_to_pose
from controller.robot import ik_select
from controller.robot.description import N_JOINTS, RobotDescription, load_description
from controller.robot.dh import dh_transforms
from controller.robot.ik_single import solve_one
from controller.robot.kinematics_closed import (
    ELBOW_TOL,
    SHOULDER_TOL,
    WRIST_TOL,
    BranchSolutions,
    nearest_turns,
    ref_array,
)
from controller.robot.opw import OPWArm
from controller.robot.ur import URArm
from controller.robot.ur_single import solve_one_ur
from controller.robot.poses import checked_poses


_EYE4 = np.eye(4)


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
        self._base_is_identity = bool(np.array_equal(self.world2base, np.eye(4)))
        self._base2world = np.linalg.inv(self.world2base)
        self._tool_inverses: dict[bytes, np.ndarray | None] = {}
        #: The closed-form solver (OPW or UR), or None when the DH rows are of neither class
        #: (the reasons are in ``closed_form_problem``); then :meth:`ik_nearest` is numeric.
        self.closed_form, self.closed_form_problem = closed_form_for(
            self.dh, (self.limits.lower + self.limits.upper) / 2)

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
        T = self._frames(qs)[:, -1] @ self._tool(tool)
        return T[0] if single else T

    def _frames(self, qs: np.ndarray) -> np.ndarray:
        """``world2frame_i`` for i = 0 (base) .. 6 (flange), (N, 6) → (N, 7, 4, 4)."""
        links = dh_transforms(self.dh, qs)
        frames = np.empty((qs.shape[0], N_JOINTS + 1, 4, 4))
        frames[:, 0] = self.world2base
        for i in range(N_JOINTS):
            frames[:, i + 1] = frames[:, i] @ links[:, i]
        return frames

    def _tool(self, tool: np.ndarray | None) -> np.ndarray:
        if tool is None:
            return self.flange2tcp
        tool = np.asarray(tool, dtype=float)
        if tool.shape != (4, 4):
            raise ValueError(f"tool must be a (4, 4) flange2tcp transform, got shape {tool.shape}")
        return tool

    # --- differential kinematics ------------------------------------------------------------

    def jacobian(self, q: np.ndarray, tool: np.ndarray | None = None) -> np.ndarray:
        """Geometric Jacobian of the TCP, expressed in the world frame.

        ``[v; w] = J @ qd``: rows 0-2 the linear velocity of the TCP point [m/s], rows 3-5 the
        angular velocity [rad/s], both in world axes (the base frame when the robot file's base
        is the identity, as for the SR4C). Equals Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame
        Jacobian (tested).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            Joint values [rad].
        tool : ndarray, shape (4, 4), optional
            Flange-to-TCP transform; the robot file's tool by default.

        Returns
        -------
        ndarray, shape (6, 6) or (N, 6, 6)
        """
        qs, single = self._as_joints(q)
        frames = self._frames(qs)
        p_tcp = (frames[:, -1] @ self._tool(tool))[:, :3, 3]
        z = frames[:, :-1, :3, 2]  # (N, 6, 3): axis of joint i is z of frame i-1
        p = frames[:, :-1, :3, 3]
        J = np.empty((qs.shape[0], 6, N_JOINTS))
        J[:, :3, :] = np.cross(z, p_tcp[:, None, :] - p).transpose(0, 2, 1)
        J[:, 3:, :] = z.transpose(0, 2, 1)
        return J[0] if single else J

    def manipulability(self, q: np.ndarray, tool: np.ndarray | None = None) -> np.ndarray | float:
        """Yoshikawa's measure ``sqrt(det(J J^T)) = |det J|`` (6,)|(N, 6) → float|(N,).

        Zero at a singularity; units m^3 (three linear rows) for the SR4C's geometric Jacobian.
        """
        m = np.abs(np.linalg.det(self.jacobian(q, tool)))
        return float(m) if np.ndim(m) == 0 else m

    # --- inverse kinematics -----------------------------------------------------------------

    @cached_property
    def turns(self) -> ik_select.TurnTable:
        """Whole-turn shifts of the joints spanning more than 2 pi (SR4C: joints 4 and 6)."""
        return ik_select.TurnTable.for_limits(self.limits.lower, self.limits.upper,
                                              (self.limits.lower + self.limits.upper) / 2)

    def _base2flange(self, T: np.ndarray, tool: np.ndarray | None) -> np.ndarray:
        """Checked world2tcp poses (N, 4, 4) (:func:`~controller.robot.poses.checked_poses`)
        → base2flange (N, 4, 4): the base and the tool taken off; no checks of T here."""
        if not self._base_is_identity:
            T = self._base2world @ T
        tcp2flange = self._tcp2flange(self._tool(tool))
        return T if tcp2flange is None else T @ tcp2flange

    def _tcp2flange(self, tcp: np.ndarray) -> np.ndarray | None:
        """The inverse of a flange2tcp transform (None for the identity), kept per tool value:
        the planner asks with the same tool for every batch of samples."""
        key = tcp.tobytes()
        inverse = self._tool_inverses.get(key, False)
        if inverse is False:
            if len(self._tool_inverses) >= 32:
                self._tool_inverses.clear()
            inverse = None if np.array_equal(tcp, _EYE4) else np.linalg.inv(tcp)
            self._tool_inverses[key] = inverse
        return inverse

    @property
    def ik_family(self) -> str:
        """``"opw"``, ``"ur"`` or ``"numeric"``: how :meth:`ik_nearest` solves this arm."""
        return "numeric" if self.closed_form is None else self.closed_form.family

    @property
    def ik_description(self) -> str:
        """One line saying which IK this arm uses and, for the numeric one, why."""
        if self.closed_form is None:
            return f"numeric IK (Pinocchio, damped least squares): no closed form applies ({self.closed_form_problem})"
        return self.closed_form.description

    def _require_closed_form(self) -> OPWArm | URArm:
        arm = self.closed_form
        if arm is None:
            raise KinematicsError(f"{self.name} has no closed-form IK: {self.closed_form_problem}; "
                                  "ik_nearest() solves it numerically")
        return arm

    def ik_all(self, T: np.ndarray, tool: np.ndarray | None = None,
               q_ref: np.ndarray | None = None, *, wrist_tol: float = WRIST_TOL,
               elbow_tol: float = ELBOW_TOL, shoulder_tol: float = SHOULDER_TOL,
               branch: int | None = None) -> ik_select.IKSolutions:
        """Every solution of one or N poses (closed form, vectorised): all eight branches, and
        on demand every whole turn of the joints spanning more than a turn within the limits.

        Branch ``b = 4 * shoulder + 2 * elbow + wrist`` (shoulder 0 front / 1 back, elbow
        0 up / 1 down, wrist 0 noflip / 1 flip; labels in
        :data:`controller.robot.kinematics_closed.BRANCH_LABELS`) is a continuous family along a
        smooth path away from singularities (the form a path planner holds a branch in);
        :meth:`branch_of` gives the branch of a joint vector. The branch ``q`` is not limit
        filtered and not unwrapped: each joint is wrapped into ``[c - pi, c + pi)`` around the
        middle ``c`` of its limits; unwrap joints spanning more than a turn with
        :meth:`nearest_turns`. A held branch whose joint jumps by 2 pi between samples has
        crossed its window's edge (for the SR4C's joint 1 that edge is its limit, +-180 deg).

        Parameters
        ----------
        T : array_like, shape (4, 4) or (N, 4, 4)
            ``world2tcp`` poses [m].
        tool : ndarray, shape (4, 4), optional
            Flange-to-TCP transform; the robot file's tool by default.
        q_ref : array_like, shape (6,), (N, 6) or (N, 8, 6), optional
            Reference joints [rad] (e.g. the previous sample's solution per branch). Used only
            where an angle is undefined: at the wrist singularity (OPW: joint 4 keeps
            ``q_ref[..., 3]`` and joint 6 takes the rest; UR: joint 6 keeps ``q_ref[..., 5]``),
            and when the wrist centre is on joint 1's axis (joint 1 keeps ``q_ref[..., 0]``).
            Zeros by default.
        wrist_tol, elbow_tol, shoulder_tol : float
            Thresholds of the singularity flags: ``|sin theta5|``, ``|sin|`` of the elbow's
            interior angle, the wrist centre's distance [m] from where front and back meet.
        branch : int, optional
            Only this branch (0..7): its column of the eight, ``q`` (N, 1, 6), flags (N, 1)
            (an OPW arm solves only it: a path held in one branch; no ``.candidates``).

        Returns
        -------
        IKSolutions
            ``q`` (N, 8, 6) [rad] and boolean ``reachable``, ``singular_wrist``,
            ``singular_elbow``, ``singular_shoulder`` (N, 8); (8, 6) and (8,) for one pose.
            Every ``q`` is finite; where ``reachable`` is False it is the clipped
            nearest-reach answer. ``.candidates`` adds the turns and the limit mask
            (:class:`~controller.robot.ik_select.IKCandidates`, (N, M, 6)); ``.solutions(i)``
            lists pose ``i``'s solutions within limits, (K, 6).

        Raises
        ------
        KinematicsError
            for an arm without a closed form (:attr:`ik_family` ``"numeric"``).
        """
        T, single = checked_poses(T)
        sol = self._solve(self._base2flange(T, tool), single, q_ref, wrist_tol, elbow_tol,
                          shoulder_tol, branch)
        return ik_select.IKSolutions(sol.q, sol.reachable, sol.singular_wrist, sol.singular_elbow,
                                     sol.singular_shoulder, self.turns, self.limits.lower,
                                     self.limits.upper)

    def _solve(self, P: np.ndarray, single: bool, q_ref: np.ndarray | None,
               wrist_tol: float = WRIST_TOL, elbow_tol: float = ELBOW_TOL,
               shoulder_tol: float = SHOULDER_TOL, branch: int | None = None) -> BranchSolutions:
        """base2flange poses (N, 4, 4) → every branch, (8, 6) / (8,) when ``single`` (or the
        ``branch`` alone): one pose takes the plain-float path (same answers, about ten times
        faster than numpy on one)."""
        arm = self._require_closed_form()
        if single:
            ref = None if q_ref is None else ref_array(q_ref, 1)[0]
            one = solve_one if isinstance(arm, OPWArm) else solve_one_ur
            sol = one(arm, P[0], ref, wrist_tol, elbow_tol, shoulder_tol)
        elif isinstance(arm, OPWArm):
            return arm.solve(P, q_ref, wrist_tol=wrist_tol, elbow_tol=elbow_tol,
                             shoulder_tol=shoulder_tol, branch=branch)
        else:
            sol = arm.solve(P, q_ref, wrist_tol=wrist_tol, elbow_tol=elbow_tol,
                            shoulder_tol=shoulder_tol)
        return sol if branch is None else sol.column(branch)

    def ik_nearest(self, T: np.ndarray, q_near: np.ndarray, weights: np.ndarray | None = None,
                   tool: np.ndarray | None = None, *, reject_singular: bool = False) -> np.ndarray:
        """The solution within limits nearest ``q_near`` (Formula 62 with per-joint weights):
        the closed form's, or the numeric IK's warm-started from ``q_near`` for an arm without
        one (:attr:`ik_family` says which).

        Parameters
        ----------
        T : array_like, shape (4, 4)
            ``world2tcp`` [m].
        q_near : array_like, shape (6,)
            Joints to stay close to [rad], e.g. the current position.
        weights : array_like, shape (6,), optional
            ``w_i`` in ``sqrt(sum w_i (q_i - q_near_i)^2)``; ones by default.
        tool : ndarray, shape (4, 4), optional
        reject_singular : bool
            Refuse solutions flagged singular (raise ``IKError(reason="singular")`` if only
            those exist).

        Returns
        -------
        ndarray, shape (6,)

        Raises
        ------
        IKError
            ``reason="unreachable"`` (out of reach), ``"joint_limit"`` (``.joint`` names the
            1-based joint that blocks the closest solution), ``"singular"``, or
            ``"no_convergence"`` (numeric IK, arms without a closed form).
        """
        q_near = self._one_q(q_near, "q_near")
        w = ik_select.check_weights(weights)
        if self.closed_form is None:
            from controller.robot.ik_numeric import solve_pose  # Pinocchio loads only when needed

            return solve_pose(self, T, q_near, tool=tool)
        if np.shape(T) != (4, 4):
            raise ValueError(f"ik_nearest takes one (4, 4) pose, got shape {np.shape(T)}")
        T, _ = checked_poses(T)
        P = self._base2flange(T, tool)
        T = T[0]
        sol = self._solve(P, True, q_near)
        sol = BranchSolutions(*(np.asarray(getattr(sol, f.name))[None] for f in fields(sol)))
        lower, upper = self.limits.lower, self.limits.upper
        cands = ik_select.nearest_turns_within(sol, self.turns, lower, upper, q_near)
        allow = ~cands.singular[0] if reject_singular else None
        m = ik_select.nearest(cands, q_near, w, allow)
        if m is not None:
            return cands.q[0, m].copy()
        cands = ik_select.expand_turns(sol, self.turns, lower, upper)    # to say why not
        if reject_singular and cands.valid[0].any():
            raise IKError(f"pose {self._pose_text(T)} is only reachable at a singularity "
                          "(wrist, elbow or shoulder); move the target away from it", reason="singular")
        raise ik_select.explain_no_solution(cands, self.limits.lower, self.limits.upper,
                                            self.joint_names, self._pose_text(T),
                                            self._reach_text(P))

    def branch_of(self, q: np.ndarray) -> np.ndarray | int:
        """The :meth:`ik_all` branch index (0..7) of joints ``q`` (6,) or (N, 6) [rad]:
        the branch a planner holds when it starts from ``q``. Int or (N,) ints."""
        b = self._require_closed_form().branch_of(q)
        return int(b) if np.ndim(b) == 0 else b

    def nearest_turns(self, q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
        """``q`` (..., 6) with joints 4 and 6 (every joint spanning > 2 pi) shifted by whole
        turns to lie nearest ``q_ref`` (broadcastable); limits not checked."""
        return nearest_turns(q, q_ref, self.turns.turn_joints)

    @cached_property
    def pinocchio(self):
        """The :class:`~controller.robot.pinocchio_model.PinocchioArm` built from the DH rows."""
        from controller.robot.pinocchio_model import PinocchioArm

        return PinocchioArm.from_robot(self)

    def _one_q(self, q: np.ndarray, name: str) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (N_JOINTS,) or not np.all(np.isfinite(q)):
            raise ValueError(f"{name} must be 6 finite joint values [rad], got shape {q.shape}")
        return q

    def _pose_text(self, T: np.ndarray) -> str:
        p = matrix_to_pose(np.asarray(T, dtype=float))
        return "(" + ", ".join(f"{v:.2f}" for v in np.r_[p[:3] * 1e3, np.degrees(p[3:])]) + ") mm/deg"

    def _reach_text(self, P: np.ndarray) -> str:
        """How far the wrist centre of base2flange poses (N, 4, 4) is from what the arm reaches."""
        arm = self._require_closed_form()
        dist = float(arm.shoulder_distance(P).min())
        near, far = arm.reach()
        return (f"the wrist centre is {dist * 1e3:.1f} mm from the shoulder, the arm reaches "
                f"{near * 1e3:.1f} to {far * 1e3:.1f} mm")


def closed_form_for(dh: np.ndarray, centers: np.ndarray) -> tuple[OPWArm | URArm | None, str]:
    """The closed form of DH rows (6, 4) [m, rad] and ``""``, or None and why neither applies.

    ``centers`` (6,) [rad]: the middles of the joint windows the answers are wrapped into.
    """
    problems = []
    for family in (OPWArm, URArm):
        try:
            return family.from_dh(dh, centers), ""
        except KinematicsError as exc:
            problems.append(f"{family.family.upper()}: {exc}")
    return None, "; ".join(problems)


def load_robot(name_or_path: str | Path = "sr4c") -> RobotModel:
    """Load a shipped robot by name (``"sr4c"``) or a robot file by path; see robots/sr4c.yaml."""
    return RobotModel(load_description(name_or_path))
