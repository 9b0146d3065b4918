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
from controller.robot.kinematics_closed import (
    ELBOW_TOL,
    SHOULDER_TOL,
    WRIST_TOL,
    BranchSolutions,
    SphericalWristArm,
    _ref_array,
    nearest_turns,
)
from controller.robot.ik_single import solve_one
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
        self._base_is_identity = bool(np.array_equal(self.world2base, np.eye(4)))
        self._base2world = np.linalg.inv(self.world2base)
        self._tool_inverses: dict[bytes, np.ndarray | None] = {}
        #: The closed-form solver, or None when the DH rows are not of its class (the reason is
        #: in ``closed_form_problem``); then :meth:`ik` uses the numeric IK.
        self.closed_form: SphericalWristArm | None = None
        self.closed_form_problem = ""
        try:
            self.closed_form = SphericalWristArm.from_dh(self.dh, (self.limits.lower + self.limits.upper) / 2)
        except KinematicsError as exc:
            self.closed_form_problem = str(exc)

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

    def _require_closed_form(self) -> SphericalWristArm:
        arm = self.closed_form
        if arm is None:
            raise KinematicsError(f"{self.name} has no closed-form IK: {self.closed_form_problem}; "
                                  "use ik() or ik_numeric()")
        return arm

    def ik_branches(self, T: np.ndarray, tool: np.ndarray | None = None,
                    q_ref: np.ndarray | None = None, *, wrist_tol: float = WRIST_TOL,
                    elbow_tol: float = ELBOW_TOL, shoulder_tol: float = SHOULDER_TOL) -> BranchSolutions:
        """Closed-form IK, all eight branches, vectorised: the form a path planner holds a branch in.

        Branch ``b = 4 * shoulder + 2 * elbow + wrist`` (shoulder 0 front / 1 back, elbow
        0 up / 1 down, wrist 0 noflip / 1 flip; labels in
        :data:`controller.robot.kinematics_closed.BRANCH_LABELS`) is a continuous family along a
        smooth path away from singularities; :meth:`branch_of` gives the branch of a joint
        vector (e.g. the path's start). No limit filtering and no turn unwrapping: each
        joint is wrapped into ``[c - pi, c + pi)`` around the middle ``c`` of its limits; unwrap
        joints 4 and 6 with :meth:`nearest_turns` and check :attr:`limits` yourself. The other
        joints' windows wrap only outside their limits, except joint 1 of the SR4C, whose limits
        are the window's edges (+-180 deg): a held branch whose joint 1 jumps by 2 pi between
        samples has crossed that limit (the back branches along the lemniscate do).

        Parameters
        ----------
        T : array_like, shape (4, 4) or (N, 4, 4)
            ``world2tcp`` poses [m].
        tool : ndarray, shape (4, 4), optional
            Flange-to-TCP transform; the robot file's tool by default.
        q_ref : array_like, shape (6,), (N, 6) or (N, 8, 6), optional
            Reference joints [rad] (e.g. the previous sample's solution per branch). Used only
            where an angle is undefined: at the wrist singularity (``sin theta5 ~ 0``; SR4C
            ``q5 = 90 deg``) joint 4 keeps ``q_ref[..., 3]`` and joint 6 takes the rest; at the
            shoulder singularity joint 1 keeps ``q_ref[..., 0]``. Zeros by default.
        wrist_tol, elbow_tol, shoulder_tol : float
            Thresholds of the flags: ``|sin theta5|``, ``|sin|`` of the elbow's interior angle,
            the wrist centre's distance [m] from joint 1's axis.

        Returns
        -------
        BranchSolutions
            ``q`` (N, 8, 6) [rad] and boolean ``reachable``, ``singular_wrist``,
            ``singular_elbow``, ``singular_shoulder`` (N, 8); (8, 6) and (8,) for one pose.
            Every ``q`` is finite; where ``reachable`` is False it is the clipped
            nearest-reach answer.
        """
        T, single = checked_poses(T)
        return self._solve(self._base2flange(T, tool), single, q_ref, wrist_tol, elbow_tol,
                           shoulder_tol)

    def _solve(self, P: np.ndarray, single: bool, q_ref: np.ndarray | None,
               wrist_tol: float = WRIST_TOL, elbow_tol: float = ELBOW_TOL,
               shoulder_tol: float = SHOULDER_TOL) -> BranchSolutions:
        """base2flange poses (N, 4, 4) → every branch, (8, 6) / (8,) when ``single``: one pose
        takes the plain-float path (same answers, about ten times faster than numpy on one)."""
        arm = self._require_closed_form()
        if single:
            ref = None if q_ref is None else _ref_array(q_ref, 1)[0]
            return solve_one(arm, P[0], ref, wrist_tol, elbow_tol, shoulder_tol)
        return arm.solve(P, q_ref, wrist_tol=wrist_tol, elbow_tol=elbow_tol,
                         shoulder_tol=shoulder_tol)

    def ik_candidates(self, T: np.ndarray, tool: np.ndarray | None = None,
                      q_ref: np.ndarray | None = None) -> ik_select.IKCandidates:
        """Every branch with every whole turn of joints 4 and 6, for (4, 4) or (N, 4, 4) poses.

        Returns :class:`~controller.robot.ik_select.IKCandidates`: ``q`` (N, M, 6) with
        ``valid`` (N, M) = reachable and within limits (N = 1 for one pose).
        """
        T, single = checked_poses(T)
        return self._candidates(self._base2flange(T, tool), single, q_ref)

    def _candidates(self, P: np.ndarray, single: bool,
                    q_ref: np.ndarray | None) -> ik_select.IKCandidates:
        """:meth:`ik_candidates` of base2flange poses (N, 4, 4), N = 1 when ``single``."""
        sol = self._solve(P, single, q_ref)
        if single:
            sol = BranchSolutions(*(np.asarray(getattr(sol, f.name))[None] for f in fields(sol)))
        return ik_select.expand_turns(sol, self.turns, self.limits.lower, self.limits.upper)

    def ik_all(self, T: np.ndarray, tool: np.ndarray | None = None,
               q_ref: np.ndarray | None = None) -> np.ndarray:
        """Every solution within limits of one pose, including the extra turns of joints 4 and 6.

        Parameters
        ----------
        T : array_like, shape (4, 4)
            ``world2tcp`` [m].
        tool : ndarray, shape (4, 4), optional
        q_ref : array_like, shape (6,), optional
            At a wrist singularity, where joint 4 could take any value, it takes ``q_ref[3]``
            (0 by default); likewise joint 1 at the shoulder singularity.

        Returns
        -------
        ndarray, shape (K, 6)
            Joint values [rad], ordered by branch index then turn; K may be 0. Use
            :meth:`ik_candidates` for N poses at once.
        """
        if np.shape(T) != (4, 4):
            raise ValueError(f"ik_all takes one (4, 4) pose, got shape {np.shape(T)}; "
                             "use ik_candidates for (N, 4, 4)")
        return self.ik_candidates(T, tool, q_ref).solutions(0)

    def ik(self, T: np.ndarray, q_near: np.ndarray, weights: np.ndarray | None = None,
           tool: np.ndarray | None = None, *, reject_singular: bool = False) -> np.ndarray:
        """The solution within limits nearest ``q_near`` (Formula 62 with per-joint weights).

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
            return self.ik_numeric(T, q_near, tool=tool)
        if np.shape(T) != (4, 4):
            raise ValueError(f"ik takes one (4, 4) pose, got shape {np.shape(T)}")
        T, _ = checked_poses(T)
        P = self._base2flange(T, tool)
        T = T[0]
        cands = self._candidates(P, True, q_near)
        allow = ~cands.singular[0] if reject_singular else None
        m = ik_select.nearest(cands, q_near, w, allow)
        if m is not None:
            return cands.q[0, m].copy()
        if reject_singular and cands.valid[0].any():
            raise IKError(f"pose {self._pose_text(T)} is only reachable at a singularity "
                          "(wrist, elbow or shoulder); move the target away from it", reason="singular")
        raise ik_select.explain_no_solution(cands, self.limits.lower, self.limits.upper,
                                            self.joint_names, self._pose_text(T),
                                            self._reach_text(P))

    def branch_of(self, q: np.ndarray) -> np.ndarray | int:
        """The :meth:`ik_branches` branch index (0..7) of joints ``q`` (6,) or (N, 6) [rad]:
        the branch a planner holds when it starts from ``q``. Int or (N,) ints."""
        b = self._require_closed_form().branch_of(q)
        return int(b) if np.ndim(b) == 0 else b

    def nearest_turns(self, q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
        """``q`` (..., 6) with joints 4 and 6 (every joint spanning > 2 pi) shifted by whole
        turns to lie nearest ``q_ref`` (broadcastable); limits not checked."""
        return nearest_turns(q, q_ref, self.turns.turn_joints)

    def ik_numeric(self, T: np.ndarray, q_near: np.ndarray, tool: np.ndarray | None = None,
                   **options) -> np.ndarray:
        """Numeric IK (Pinocchio, damped least squares) warm-started from ``q_near``.

        For arms without a closed form and to cross-check it. ``options`` go to
        :func:`controller.robot.ik_numeric.solve_dls`. Returns (6,) within limits (joints 4
        and 6 turned toward ``q_near``); raises ``IKError`` (``"no_convergence"`` or
        ``"joint_limit"``).
        """
        from controller.robot.ik_numeric import solve_pose

        return solve_pose(self, T, self._one_q(q_near, "q_near"), tool, **options)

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


def load_robot(name_or_path: str | Path = "sr4c") -> RobotModel:
    """Load a shipped robot by name (``"sr4c"``) or a robot file by path; see robots/sr4c.yaml."""
    return RobotModel(load_description(name_or_path))
