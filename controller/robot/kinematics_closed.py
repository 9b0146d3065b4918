"""Closed-form inverse kinematics of a six-axis arm with a spherical wrist, vectorised numpy.

The arm class is the one of the SR4C (and of most 6R industrial arms, PUMA-like standard DH):
``alpha = (90, 0, 90, -90, 90, 0) deg``, ``a4 = a5 = a6 = 0``, ``d2 = d3 = d5 = 0``; ``a1, d1,
a2, a3, d4, d6`` free. :meth:`SphericalWristArm.from_dh` says which DH entry rules an arm out;
such arms use the numeric IK (:mod:`controller.robot.ik_numeric`) instead.

Branches
--------
Each pose has up to eight solutions, indexed ``b = 4 * shoulder + 2 * elbow + wrist``:

- ``shoulder`` 0 = front (joint 1 faces the wrist centre), 1 = back (joint 1 turned by pi);
- ``elbow`` 0 = up (the elbow lies above the shoulder-to-wrist line wherever that line points
  away from joint 1's axis, i.e. always at the back and in front unless the wrist centre is
  within ``a1`` of the axis; the label follows the sign of the elbow's interior angle so that
  it stays continuous there), 1 = down;
- ``wrist`` 0 = no flip (``sin(theta5) >= 0``, ``theta5 = q5 + offset5`` the DH angle), 1 = flip
  (``theta5 -> -theta5``, ``theta4 -> theta4 + pi``, ``theta6 -> theta6 + pi``).

Along a smooth Cartesian path that stays away from singularities, the solution of a fixed
branch ``b`` is a smooth joint path up to 2 pi wraps where a joint crosses its window's edge:
joints 4 and 6 (unwrap them with :func:`nearest_turns`) and, for the SR4C, joint 1 at +-180 deg,
which is also its limit. :meth:`SphericalWristArm.branch_of` names the branch of joint values. At a singularity two branches meet
(wrist: ``w = 0`` and ``w = 1``; elbow: ``e = 0`` and ``e = 1``; shoulder: ``s = 0`` and ``s = 1``)
and a continuous joint motion *through* it continues in the other branch of that pair.

Singularities give finite answers, never NaN:

- wrist (``sin theta5 ~ 0``, joint axes 4 and 6 aligned; for the SR4C at ``q5 = 90 deg`` because
  of its -90 deg offset): joint 4 keeps the reference ``q_ref[3]`` once ``|sin theta5|`` falls
  below :data:`EXACT_EPS`, and joint 6 takes the rest of the rotation, so FK still matches;
- shoulder (wrist centre on joint 1's axis): joint 1 keeps ``q_ref[0]``;
- elbow (arm stretched or folded): the elbow cosine is clipped to [-1, 1]; poses beyond reach
  get the clipped (nearest-reach) answer with ``reachable = False``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller.errors import KinematicsError

N_BRANCHES = 8
#: Below this |sin theta5| (or wrist-centre distance from axis 1, in m) the angle is numerically
#: undefined and the reference value is used instead.
EXACT_EPS = 1e-10
#: Default thresholds for the singularity flags: |sin theta5|, |sin| of the elbow's interior
#: angle, and the wrist centre's distance from joint 1's axis [m].
WRIST_TOL = 1e-3
ELBOW_TOL = 1e-3
SHOULDER_TOL = 1e-3
#: Poses whose elbow cosine exceeds 1 by at most this are still reachable (rounding).
REACH_TOL = 1e-10

_ALPHA = np.radians([90.0, 0.0, 90.0, -90.0, 90.0, 0.0])


def branch_parts(b: int) -> tuple[int, int, int]:
    """``(shoulder, elbow, wrist)`` of branch index ``b`` (0..7), each 0 or 1."""
    if not 0 <= int(b) < N_BRANCHES:
        raise ValueError(f"branch index must be 0..7, got {b}")
    return (int(b) >> 2) & 1, (int(b) >> 1) & 1, int(b) & 1


def branch_label(b: int) -> str:
    """Readable name of branch ``b``, e.g. ``"front up noflip"``."""
    s, e, w = branch_parts(b)
    return f"{('front', 'back')[s]} {('up', 'down')[e]} {('noflip', 'flip')[w]}"


BRANCH_LABELS: tuple[str, ...] = tuple(branch_label(b) for b in range(N_BRANCHES))


@dataclass(frozen=True)
class BranchSolutions:
    """Every branch's solution for N poses; see the module docstring for the branch index.

    Attributes
    ----------
    q : ndarray, shape (N, 8, 6) (or (8, 6) for one pose)
        Joint values [rad], each joint wrapped into its window ``[c - pi, c + pi)`` around the
        middle ``c`` of its limits; not limit-filtered and not unwrapped toward any reference.
    reachable : ndarray of bool, shape (N, 8) (or (8,))
        False where the pose is beyond the arm's reach for that branch (``q`` is then the clipped,
        nearest-reach answer: finite but with FK away from the pose).
    singular_wrist, singular_elbow, singular_shoulder : ndarray of bool, shape (N, 8) (or (8,))
        The branch is within the flag tolerance of that singularity.
    """

    q: np.ndarray
    reachable: np.ndarray
    singular_wrist: np.ndarray
    singular_elbow: np.ndarray
    singular_shoulder: np.ndarray

    @property
    def singular(self) -> np.ndarray:
        """Any of the three singularity flags, shape (N, 8)."""
        return self.singular_wrist | self.singular_elbow | self.singular_shoulder


@dataclass(frozen=True)
class SphericalWristArm:
    """Geometry of the supported arm class (metres, radians), built from DH rows.

    ``offset`` (6,) maps joint values to DH angles (``theta = q + offset``); ``centers`` (6,)
    are the middles of the joint windows the answers are wrapped into.
    """

    a1: float
    d1: float
    a2: float
    a3: float
    d4: float
    d6: float
    offset: np.ndarray
    centers: np.ndarray

    @classmethod
    def from_dh(cls, dh: np.ndarray, centers: np.ndarray | None = None) -> "SphericalWristArm":
        """Check that DH rows (6, 4) ``a, alpha, d, offset`` [m, rad] are of the supported class.

        Raises :class:`KinematicsError` naming the first DH entry that differs.
        """
        dh = np.asarray(dh, dtype=float)
        if dh.shape != (6, 4):
            raise ValueError(f"dh must have shape (6, 4), got {dh.shape}")
        a, alpha, d, offset = dh.T
        for i in range(6):
            if abs(np.sin((alpha[i] - _ALPHA[i]) / 2)) > 1e-12:
                raise KinematicsError(
                    f"dh[{i}].alpha is {np.degrees(alpha[i]):g} deg; the closed-form IK needs "
                    f"{np.degrees(_ALPHA[i]):g} deg there: use the numeric IK for this arm")
        for key, values, rows in (("a", a, (3, 4, 5)), ("d", d, (1, 2, 4))):
            for i in rows:
                if abs(values[i]) > 1e-12:
                    raise KinematicsError(
                        f"dh[{i}].{key} is {values[i] * 1e3:g} mm; the closed-form IK needs 0 "
                        "(spherical wrist, no shoulder offset): use the numeric IK for this arm")
        if a[1] <= 0 or np.hypot(a[2], d[3]) <= 0:
            raise KinematicsError("dh[1].a and the forearm (dh[2].a, dh[3].d) must be non-zero")
        return cls(a1=float(a[0]), d1=float(d[0]), a2=float(a[1]), a3=float(a[2]), d4=float(d[3]),
                   d6=float(d[5]), offset=offset.copy(),
                   centers=np.zeros(6) if centers is None else np.asarray(centers, float).copy())

    # --- the solver -------------------------------------------------------------------------

    def solve(self, base2flange: np.ndarray, q_ref: np.ndarray | None = None, *,
              wrist_tol: float = WRIST_TOL, elbow_tol: float = ELBOW_TOL,
              shoulder_tol: float = SHOULDER_TOL) -> BranchSolutions:
        """All eight branches for N flange poses in the base frame.

        Parameters
        ----------
        base2flange : ndarray, shape (N, 4, 4)
            Flange poses [m] relative to the robot base (tool and base already removed).
        q_ref : ndarray, shape (6,), (N, 6) or (N, 8, 6), optional
            Reference joints [rad], used only where an angle is undefined: ``q_ref[..., 3]`` for
            joint 4 at the wrist singularity, ``q_ref[..., 0]`` for joint 1 at the shoulder one
            (per-branch refs: branch ``4 s``'s joint 1). Zeros by default.
        wrist_tol, elbow_tol, shoulder_tol : float
            Flag thresholds (see :data:`WRIST_TOL` ...).

        Returns
        -------
        BranchSolutions
            Arrays of shape (N, 8, 6) and (N, 8).
        """
        T = base2flange
        n = T.shape[0]
        ref = _ref_array(q_ref, n)  # (N, 8, 6), read only where an angle is undefined
        off, ctr = self.offset, self.centers
        R = T[:, :3, :3]
        # Wrist centre: back from the flange along its z axis (a6 = alpha6 = 0).
        wx = T[:, 0, 3] - self.d6 * R[:, 0, 2]
        wy = T[:, 1, 3] - self.d6 * R[:, 1, 2]
        wz = T[:, 2, 3] - self.d6 * R[:, 2, 2]
        rho = np.hypot(wx, wy)

        # Joint 1, (N, 2) for front / back; the back is the front turned by pi.
        t1f = np.arctan2(wy, wx)
        t1 = np.empty((n, 2))
        t1[:, 0] = t1f
        t1[:, 1] = np.where(t1f < 0, t1f + np.pi, t1f - np.pi)
        c1 = np.empty((n, 2))
        s1 = np.empty((n, 2))
        with np.errstate(invalid="ignore", divide="ignore"):
            c1[:, 0] = wx / rho
            s1[:, 0] = wy / rho
        on_axis = rho < EXACT_EPS
        if on_axis.any():  # wrist centre on joint 1's axis: joint 1 keeps its reference
            t1[on_axis] = ref[on_axis][:, [0, 4], 0] + off[0]
            c1[on_axis, 0] = np.cos(t1[on_axis, 0])
            s1[on_axis, 0] = np.sin(t1[on_axis, 0])
        c1[:, 1] = -c1[:, 0]
        s1[:, 1] = -s1[:, 0]
        if on_axis.any():
            c1[on_axis, 1] = np.cos(t1[on_axis, 1])
            s1[on_axis, 1] = np.sin(t1[on_axis, 1])
        r = c1 * wx[:, None] + s1 * wy[:, None] - self.a1  # (N, 2) along joint 1's x
        h = (wz - self.d1)[:, None]

        # Elbow: the planar 2R arm a2, L3 (the forearm seen from the elbow). With the interior
        # angle +-a, theta3 = psi +- a and theta2 = atan2(h, r) -+ b.
        L3 = np.hypot(self.a3, self.d4)
        psi = np.arctan2(self.d4, self.a3)
        D = (r * r + h * h - self.a2 ** 2 - L3 ** 2) / (2 * self.a2 * L3)
        reach = np.abs(D) <= 1 + REACH_TOL
        Dc = np.clip(D, -1.0, 1.0)
        sin_abs = np.sqrt(1.0 - Dc * Dc)
        a = np.arctan2(sin_abs, Dc)
        b = np.arctan2(L3 * sin_abs, self.a2 + L3 * Dc)
        gamma = np.arctan2(h, r)
        # Interior angle sign per (shoulder, elbow): "up" is -a in front, +a at the back.
        sign = np.array([[-1.0, 1.0], [1.0, -1.0]])
        t3 = psi + sign * a[:, :, None]  # (N, 2, 2)
        t2 = gamma[:, :, None] - sign * b[:, :, None]
        t23 = (gamma + psi)[:, :, None] + sign * (a - b)[:, :, None]
        c23, s23 = np.cos(t23), np.sin(t23)

        # Wrist: R36 = R03^T R06, R03 = Rz(t1) Rx(90) Rz(t23) Rx(90), columns x3, y3, z3 =
        # (c1 c23, s1 c23, s23), (s1, -c1, 0), (c1 s23, s1 s23, -c23).
        u0 = (c1 * R[:, 0, 0, None] + s1 * R[:, 1, 0, None])[:, :, None]
        u2 = (c1 * R[:, 0, 2, None] + s1 * R[:, 1, 2, None])[:, :, None]
        R20 = R[:, 2, 0, None, None]
        R22 = R[:, 2, 2, None, None]
        r11 = c23 * u0 + s23 * R20
        r31 = s23 * u0 - c23 * R20
        r13 = c23 * u2 + s23 * R22
        r33 = s23 * u2 - c23 * R22
        r21 = (s1 * R[:, 0, 0, None] - c1 * R[:, 1, 0, None])[:, :, None]
        r23 = (s1 * R[:, 0, 2, None] - c1 * R[:, 1, 2, None])[:, :, None]
        s5 = np.hypot(r13, r23)  # (N, 2, 2), = |sin theta5|
        t5 = np.arctan2(s5, r33)
        t4 = np.arctan2(r23, r13)
        # Joint 6 from the residual Rz(t6) = (Rz4 Rx(-90) Rz5 Rx(90))^T R36 with
        # (c4, s4) = (r13, r23) / s5 and (c5, s5) = (r33, s5), both arguments scaled by s5 > 0.
        t6 = np.arctan2(r13 * r21 - r23 * r11, r33 * (r13 * r11 + r23 * r21) - s5 * s5 * r31)

        shape = (n, 2, 2, 2)
        out = np.empty(shape + (6,))
        out[..., 0] = _wrap(t1 - off[0], ctr[0])[:, :, None, None]
        out[..., 1] = _wrap(t2 - off[1], ctr[1])[..., None]
        out[..., 2] = _wrap(t3 - off[2], ctr[2])[..., None]
        for j, angle, flip in ((3, t4, np.pi), (4, t5, None), (5, t6, np.pi)):
            base = _wrap(angle - off[j], ctr[j])
            out[..., 0, j] = base
            if flip is None:  # theta5 -> -theta5
                out[..., 1, j] = _wrap(-angle - off[j], ctr[j])
            else:  # theta -> theta + pi, still inside the window
                out[..., 1, j] = np.where(base < ctr[j], base + np.pi, base - np.pi)
        degenerate = s5 < EXACT_EPS
        if degenerate.any():
            self._fill_wrist_singular(out, degenerate, ref, r11, np.broadcast_to(r21, r11.shape), r31, t5)
        q = out.reshape(n, N_BRANCHES, 6)

        def per_branch(mask, axes):
            return np.broadcast_to(np.expand_dims(mask, axes), shape).reshape(n, N_BRANCHES)

        return BranchSolutions(q=q, reachable=per_branch(reach, (2, 3)),
                               singular_wrist=per_branch(s5 < wrist_tol, 3),
                               singular_elbow=per_branch(sin_abs < elbow_tol, (2, 3)),
                               singular_shoulder=per_branch(rho < shoulder_tol, (1, 2, 3)))

    def _fill_wrist_singular(self, out, degenerate, ref, r11, r21, r31, t5) -> None:
        """Where |sin theta5| < EXACT_EPS joint 4 is undefined: keep the reference's joint 4 in
        both wrist branches and give joint 6 the rest of the rotation (FK stays exact)."""
        ref = ref.reshape(out.shape)
        idx = np.nonzero(degenerate)
        for w, theta5 in ((0, t5[idx]), (1, -t5[idx])):
            sel = idx + (np.full(len(idx[0]), w),)
            t4 = ref[sel][:, 3] + self.offset[3]
            c4, s4 = np.cos(t4), np.sin(t4)
            c5, sn5 = np.cos(theta5), np.sin(theta5)
            a11, a21, a31 = r11[idx], r21[idx], r31[idx]
            t6 = np.arctan2(-s4 * a11 + c4 * a21, c4 * c5 * a11 + s4 * c5 * a21 - sn5 * a31)
            out[sel + (np.full(len(idx[0]), 3),)] = _wrap(t4 - self.offset[3], self.centers[3])
            out[sel + (np.full(len(idx[0]), 4),)] = _wrap(theta5 - self.offset[4], self.centers[4])
            out[sel + (np.full(len(idx[0]), 5),)] = _wrap(t6 - self.offset[5], self.centers[5])

    def branch_of(self, q: np.ndarray) -> np.ndarray:
        """Branch index (0..7) that joint values ``q`` (..., 6) [rad] belong to, shape (...).

        The inverse of :meth:`solve`'s labelling: ``solve(fk(q)).q[branch_of(q)]`` is ``q``
        (up to whole turns). On a singularity (where two branches meet) either may be returned.
        """
        theta = np.asarray(q, dtype=float) + self.offset
        t2, t3, t5 = theta[..., 1], theta[..., 2], theta[..., 4]
        t23 = t2 + t3
        # Wrist centre along joint 1's x axis: front when positive.
        along = self.a1 + self.a2 * np.cos(t2) + self.a3 * np.cos(t23) + self.d4 * np.sin(t23)
        back = along < 0
        interior = np.sin(t3 - np.arctan2(self.d4, self.a3))
        down = np.where(back, interior < 0, interior > 0)
        flip = np.sin(t5) < 0
        return 4 * back.astype(int) + 2 * down.astype(int) + flip.astype(int)

    def reach(self) -> tuple[float, float]:
        """Nearest and farthest distance [m] of the wrist centre from the shoulder (frame 1)."""
        L3 = float(np.hypot(self.a3, self.d4))
        return abs(self.a2 - L3), self.a2 + L3

    def shoulder_distance(self, base2flange: np.ndarray) -> np.ndarray:
        """Distance [m] of the wrist centre from the front shoulder point, (N, 4, 4) → (N, 2).

        Column 0 for the front shoulder, 1 for the back one; compare with :meth:`reach`.
        """
        w = base2flange[:, :3, 3] - self.d6 * base2flange[:, :3, 2]
        rho = np.hypot(w[:, 0], w[:, 1])
        r = np.stack([rho - self.a1, -rho - self.a1], axis=1)
        return np.hypot(r, (w[:, 2] - self.d1)[:, None])


def _ref_array(q_ref: np.ndarray | None, n: int) -> np.ndarray:
    """Reference joints broadcast to (N, 8, 6)."""
    if q_ref is None:
        return np.broadcast_to(np.zeros(6), (n, N_BRANCHES, 6))
    q_ref = np.asarray(q_ref, dtype=float)
    if q_ref.shape == (6,):
        q_ref = q_ref[None, None, :]
    elif q_ref.shape == (n, 6):
        q_ref = q_ref[:, None, :]
    elif q_ref.shape != (n, N_BRANCHES, 6):
        raise ValueError(f"q_ref must have shape (6,), ({n}, 6) or ({n}, 8, 6), got {q_ref.shape}")
    return np.broadcast_to(q_ref, (n, N_BRANCHES, 6))


def _wrap(x: np.ndarray, center: float) -> np.ndarray:
    """Wrap angles already within 2 pi of the window ``[center - pi, center + pi)`` into it."""
    lo, hi = center - np.pi, center + np.pi
    if x.size and lo <= x.min() and x.max() < hi:
        return x
    x = np.where(x >= hi, x - 2 * np.pi, x)
    return np.where(x < lo, x + 2 * np.pi, x)


def wrap_to_window(q: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """Joint values wrapped into ``[centers - pi, centers + pi)``, any shape (..., 6)."""
    return (q - centers + np.pi) % (2 * np.pi) - np.pi + centers


def nearest_turns(q: np.ndarray, q_ref: np.ndarray, turn_joints: tuple[int, ...] = (3, 5)) -> np.ndarray:
    """Shift the turn joints of ``q`` by whole turns to lie nearest ``q_ref``.

    Parameters
    ----------
    q : array_like, shape (..., 6)
        Joint values [rad] (e.g. a :class:`BranchSolutions` ``q`` of shape (N, 8, 6)).
    q_ref : array_like, broadcastable to ``q``
        Reference joints [rad], e.g. the previous sample of a path.
    turn_joints : tuple of int
        0-based joints that may turn more than once (joints 4 and 6: ``(3, 5)``).

    Returns
    -------
    ndarray, the broadcast shape of ``q`` and ``q_ref``
        ``q`` with ``q[..., j] + 2 pi k`` nearest ``q_ref[..., j]`` for each turn joint ``j``;
        other joints unchanged. Limits are not checked.
    """
    q = np.asarray(q, dtype=float)
    q_ref = np.asarray(q_ref, dtype=float)
    if q.shape[-1:] != (6,):
        raise ValueError(f"q must have shape (..., 6), got {q.shape}")
    q = np.array(np.broadcast_to(q, np.broadcast_shapes(q.shape, q_ref.shape)))
    for j in turn_joints:
        ref_j = q_ref[..., j]
        q[..., j] += 2 * np.pi * np.round((ref_j - q[..., j]) / (2 * np.pi))
    return q
