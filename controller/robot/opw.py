"""Closed-form IK of the ortho-parallel arms with a spherical wrist (OPW), vectorised numpy.

The class and its seven parameters are those of Brandstötter, Angerer and Hofbaur, *An
Analytical Solution of the Inverse Kinematics Problem of Industrial Serial Manipulators with an
Ortho-parallel Basis and a Spherical Wrist* (2014): joint 1 vertical; joint 2 horizontal at
``a1`` from joint 1's axis and ``c1`` above the base; joint 3 parallel to joint 2 at ``c2``; the
wrist centre ``c3`` along joint 4's axis and ``a2`` across it from joint 3, ``b`` sideways (along
joint 2's axis) from joint 1's; the flange ``c4`` beyond the wrist centre along joint 6.
In the arm's own zero pose (upright) its forward kinematics is

    R = Rz(t1) Ry(t2 + t3) Rz(t4) Ry(t5) Rz(t6),   p = C + c4 R e_z,
    C = Rz(t1) (a1 + c2 sin t2 + a2 cos t23 + c3 sin t23,  b,  c1 + c2 cos t2 - a2 sin t23 + c3 cos t23),

and a robot's joint value maps to it by an axis sign and an offset: ``t_i = sign_i q_i + offset_i``.
:meth:`OPWArm.from_dh` finds the seven lengths, the signs and offsets of a robot file's DH rows
from the geometry of its joint axes, and proves them by comparing both forward kinematics.

Branches and singularities follow :mod:`controller.robot.kinematics_closed` (index
``4 shoulder + 2 elbow + wrist``): front means the wrist centre lies on the side of joint 1's axis
that the shoulder offset ``a1`` points to; up means the elbow lies above the shoulder-to-wrist
line there (the sign of the elbow's interior angle, mirrored at the back); no flip means
``sin`` of the robot file's DH angle of joint 5 is ``>= 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controller.errors import KinematicsError
from controller.robot.dh import dh_frames
from controller.robot.kinematics_closed import (
    EXACT_EPS,
    REACH_TOL,
    WRIST_TOL,
    ELBOW_TOL,
    SHOULDER_TOL,
    BranchSolutions,
    branch_parts,
    check_dh_entries,
    per_branch,
    ref_array,
    verify_fk,
    wrap,
)

#: The OPW class in standard DH: alpha per row (None: +-90 deg), and the entries that must be 0.
_ALPHA = ("perpendicular", "parallel", "perpendicular", "perpendicular", "perpendicular", "parallel")
_ZERO = (("a", (3, 4, 5)), ("d", (4,)))
#: Elbow interior-angle sign per (shoulder, elbow): up is +acos in front, -acos at the back.
_SIGMA = np.array([[1.0, -1.0], [-1.0, 1.0]])


@dataclass(frozen=True)
class OPWParameters:
    """The seven lengths [m], and per joint ``t_i = signs_i q_i + offsets_i`` [rad]."""

    a1: float
    a2: float
    b: float
    c1: float
    c2: float
    c3: float
    c4: float
    signs: tuple[float, ...]
    offsets: tuple[float, ...]

    def fk(self, q: np.ndarray) -> np.ndarray:
        """Flange poses in the base frame, (N, 6) [rad] → (N, 4, 4) [m] (the formula above)."""
        t = np.asarray(q, dtype=float) * self.signs + self.offsets
        t1, t2, t23 = t[:, 0], t[:, 1], t[:, 1] + t[:, 2]
        x = self.a1 + self.c2 * np.sin(t2) + self.a2 * np.cos(t23) + self.c3 * np.sin(t23)
        z = self.c1 + self.c2 * np.cos(t2) - self.a2 * np.sin(t23) + self.c3 * np.cos(t23)
        R = _rz(t1) @ _ry(t23) @ _rz(t[:, 3]) @ _ry(t[:, 4]) @ _rz(t[:, 5])
        T = np.zeros((len(t), 4, 4))
        T[:, :3, :3] = R
        T[:, 0, 3] = np.cos(t1) * x - np.sin(t1) * self.b
        T[:, 1, 3] = np.sin(t1) * x + np.cos(t1) * self.b
        T[:, 2, 3] = z
        T[:, :3, 3] += self.c4 * R[:, :, 2]
        T[:, 3, 3] = 1.0
        return T


def _rz(t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    R = np.zeros(np.shape(t) + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


def _ry(t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    R = np.zeros(np.shape(t) + (3, 3))
    R[..., 0, 0], R[..., 0, 2], R[..., 2, 0], R[..., 2, 2], R[..., 1, 1] = c, s, -s, c, 1.0
    return R


def _snap(v: float) -> float:
    """``v`` with rounding noise (below 1e-12) dropped."""
    return 0.0 if abs(v) < 1e-12 else float(v)


def opw_parameters(dh: np.ndarray) -> tuple[OPWParameters, float]:
    """The OPW parameters of DH rows (6, 4) of the OPW class, and the wrist-label sign.

    Read off the joint axes at ``q = 0``; the wrist sign is +1 where the OPW angle ``t5`` and the
    DH angle of joint 5 have the same sine, -1 where they are opposite. Raises
    :class:`KinematicsError` when the forward kinematics do not agree (not of the class).
    """
    F = dh_frames(dh, np.zeros((1, 6)))[0]
    z = F[:6, :3, 2]      # z[i]: joint i+1's axis
    p = F[:, :3, 3]       # p[i]: a point on joint i+1's axis (i < 6); p[6] the flange
    ez = np.array([0.0, 0.0, 1.0])
    y = z[1].copy()
    x = np.cross(y, ez)
    a1 = float(p[1] @ x)
    if a1 < -1e-12:       # orient the arm's plane so that the shoulder offset points forward
        x, y, a1 = -x, -y, -a1
    signs = np.ones(6)
    offsets = np.zeros(6)
    offsets[0] = math.atan2(x[1], x[0])
    signs[1] = 1.0 if z[1] @ y > 0 else -1.0
    signs[2] = 1.0 if z[2] @ y > 0 else -1.0
    c1 = float(p[1] @ ez)
    upper = p[2] - p[1]
    upper -= (upper @ y) * y
    c2 = float(np.linalg.norm(upper))
    offsets[1] = math.atan2(upper @ x, upper @ ez)
    wrist = p[4]
    b = float(wrist @ y)
    fore = wrist - p[2]
    fore -= (fore @ y) * y
    axis4 = z[3] if fore @ z[3] >= 0 else -z[3]
    signs[3] = 1.0 if z[3] @ axis4 > 0 else -1.0
    t23 = math.atan2(axis4 @ x, axis4 @ ez)
    across = math.cos(t23) * x - math.sin(t23) * ez
    c3, a2 = float(fore @ axis4), float(fore @ across)
    offsets[2] = t23 - offsets[1]
    R0c = _rz(offsets[0]) @ _ry(t23)
    e5 = R0c.T @ z[4]
    offsets[3] = math.atan2(-e5[0], e5[1])
    R04 = R0c @ _rz(offsets[3])
    out = F[6, :3, 2]     # the flange's normal: joint 6's axis, either way round (alpha6 0 or 180)
    signs[5] = 1.0 if z[5] @ out > 0 else -1.0
    e6 = R04.T @ out
    offsets[4] = math.atan2(e6[0], e6[2])
    M = (R04 @ _ry(offsets[4])).T @ F[6, :3, :3]
    offsets[5] = math.atan2(M[1, 0], M[0, 0])
    c4 = float((p[6] - wrist) @ out)
    params = OPWParameters(a1=_snap(a1), a2=_snap(a2), b=_snap(b), c1=_snap(c1), c2=c2, c3=_snap(c3),
                           c4=_snap(c4), signs=tuple(signs.tolist()),
                           offsets=tuple(_snap(wrap(o, 0.0)) for o in offsets))
    if c2 <= 1e-9 or math.hypot(a2, c3) <= 1e-9:
        raise KinematicsError("the upper arm or the forearm has zero length: use the numeric IK")
    verify_fk(dh, params.fk, "OPW")
    wrist_sign = 1.0 if math.cos(dh[4, 3] - params.offsets[4]) > 0 else -1.0
    return params, wrist_sign


@dataclass(frozen=True)
class OPWArm:
    """An OPW arm's closed form: its parameters, wrist-label sign and joint windows [rad].

    ``centers`` (6,) are the middles of the joint windows ``[c - pi, c + pi)`` answers are
    wrapped into (the middles of the joint limits).
    """

    params: OPWParameters
    wrist_sign: float
    centers: np.ndarray
    family = "opw"

    @classmethod
    def from_dh(cls, dh: np.ndarray, centers: np.ndarray | None = None) -> "OPWArm":
        """The closed form of DH rows (6, 4) ``a, alpha, d, offset`` [m, rad], or a
        :class:`KinematicsError` naming the first DH entry outside the class."""
        dh = np.asarray(dh, dtype=float)
        if dh.shape != (6, 4):
            raise ValueError(f"dh must have shape (6, 4), got {dh.shape}")
        check_dh_entries(dh, _ALPHA, _ZERO, "spherical wrist, ortho-parallel arm")
        params, wrist_sign = opw_parameters(dh)
        return cls(params=params, wrist_sign=wrist_sign,
                   centers=np.zeros(6) if centers is None else np.asarray(centers, float).copy())

    @property
    def description(self) -> str:
        """One line naming the family and its parameters (mm, deg)."""
        p = self.params
        lengths = ", ".join(f"{k} {getattr(p, k) * 1e3:.6g}" for k in ("a1", "a2", "b", "c1", "c2", "c3", "c4"))
        signs = " ".join("+" if s > 0 else "-" for s in p.signs)
        offsets = ", ".join(f"{math.degrees(o):.6g}" for o in p.offsets)
        return f"OPW closed form: {lengths} mm; axis signs {signs}; offsets ({offsets}) deg"

    # --- the solver -------------------------------------------------------------------------

    def solve(self, base2flange: np.ndarray, q_ref: np.ndarray | None = None, *,
              wrist_tol: float = WRIST_TOL, elbow_tol: float = ELBOW_TOL,
              shoulder_tol: float = SHOULDER_TOL, branch: int | None = None) -> BranchSolutions:
        """All eight branches for N flange poses in the base frame (or one ``branch``).

        Parameters
        ----------
        base2flange : ndarray, shape (N, 4, 4)
            Flange poses [m] relative to the robot base (tool and base already removed).
        q_ref : ndarray, shape (6,), (N, 6) or (N, 8, 6), optional
            Reference joints [rad], read only where an angle is undefined: ``q_ref[..., 3]`` for
            joint 4 at the wrist singularity, ``q_ref[..., 0]`` for joint 1 when the wrist
            centre is on joint 1's axis (per-branch refs: branch ``4 s``'s). Zeros by default.
        wrist_tol, elbow_tol, shoulder_tol : float
            Flag thresholds: ``|sin t5|``, ``|sin|`` of the elbow's interior angle, and the wrist
            centre's distance [m] from where front and back meet (joint 1's axis when b = 0).
        branch : int, optional
            Only this branch (0..7): arrays (N, 1, 6) and (N, 1), its column of the eight, for
            about a quarter of the work (a path followed in a known branch needs no other).

        Returns
        -------
        BranchSolutions
            Arrays of shape (N, 8, 6) and (N, 8).
        """
        # the shoulders, elbows and wrists computed: both of each, or the branch's own
        sh, el, wr = ((0, 1),) * 3 if branch is None else tuple((x,) for x in branch_parts(branch))
        p = self.params
        T = base2flange
        n = T.shape[0]
        sg, off, ctr = np.asarray(p.signs), np.asarray(p.offsets), self.centers
        R = T[:, :3, :3]
        cx = T[:, 0, 3] - p.c4 * R[:, 0, 2]
        cy = T[:, 1, 3] - p.c4 * R[:, 1, 2]
        cz = T[:, 2, 3] - p.c4 * R[:, 2, 2]
        rho2 = cx * cx + cy * cy
        m = np.sqrt(np.maximum(rho2 - p.b * p.b, 0.0))
        lateral_ok = rho2 >= p.b * p.b - REACH_TOL
        phi = np.arctan2(cy, cx)
        beta = np.arctan2(p.b, m)
        t1 = np.stack([phi - beta if s == 0 else phi + beta - np.pi for s in sh], axis=1)
        on_axis = rho2 < EXACT_EPS * EXACT_EPS
        ref = None
        if on_axis.any() or q_ref is not None:
            ref = ref_array(q_ref, n)
        if on_axis.any():  # wrist centre on joint 1's axis: joint 1 keeps its reference
            t1[on_axis] = ref[on_axis][:, [4 * s for s in sh], 0] * sg[0] + off[0]
        c1, s1 = np.cos(t1), np.sin(t1)
        xr = c1 * cx[:, None] + s1 * cy[:, None] - p.a1  # (N, 2) forward of joint 2
        h = (cz - p.c1)[:, None]

        k = math.hypot(p.a2, p.c3)
        psi = math.atan2(p.a2, p.c3)
        D = (xr * xr + h * h - p.c2 ** 2 - k * k) / (2 * p.c2 * k)
        reach = (np.abs(D) <= 1 + REACH_TOL) & lateral_ok[:, None]
        Dc = np.clip(D, -1.0, 1.0)
        sin_abs = np.sqrt(1.0 - Dc * Dc)
        a = np.arctan2(sin_abs, Dc)
        bb = np.arctan2(k * sin_abs, p.c2 + k * Dc)
        gamma = np.arctan2(xr, h)
        sigma = _SIGMA[np.ix_(sh, el)]
        phi_e = sigma * a[:, :, None]                        # (N, 2, 2) interior angle
        t2 = gamma[:, :, None] - sigma * bb[:, :, None]
        t3 = phi_e - psi
        t23 = t2 + t3
        c23, s23 = np.cos(t23), np.sin(t23)

        # Wrist: Rce = Ry(t23)^T Rz(t1)^T R = Rz(t4) Ry(t5) Rz(t6).
        u0 = (c1 * R[:, 0, 0, None] + s1 * R[:, 1, 0, None])[:, :, None]
        u2 = (c1 * R[:, 0, 2, None] + s1 * R[:, 1, 2, None])[:, :, None]
        v0 = (c1 * R[:, 1, 0, None] - s1 * R[:, 0, 0, None])[:, :, None]
        v2 = (c1 * R[:, 1, 2, None] - s1 * R[:, 0, 2, None])[:, :, None]
        R20, R22 = R[:, 2, 0, None, None], R[:, 2, 2, None, None]
        r02 = c23 * u2 - s23 * R22
        r22 = s23 * u2 + c23 * R22
        r00 = c23 * u0 - s23 * R20
        r20 = s23 * u0 + c23 * R20
        s5 = np.hypot(r02, v2)
        t5 = np.arctan2(s5, r22)
        t4 = np.arctan2(v2, r02)
        # Joint 6 from the residual Rz(t6) = (Rz(t4) Ry(t5))^T Rce applied to e_x, both
        # arguments scaled by s5 > 0: exact down to |sin t5| ~ EXACT_EPS.
        t6 = np.arctan2(r02 * v0 - v2 * r00, r22 * (r02 * r00 + v2 * v0) - s5 * s5 * r20)

        shape = (n, len(sh), len(el), len(wr))
        out = np.empty(shape + (6,))
        out[..., 0] = wrap(sg[0] * (t1 - off[0]), ctr[0])[:, :, None, None]
        out[..., 1] = wrap(sg[1] * (t2 - off[1]), ctr[1])[..., None]
        out[..., 2] = wrap(sg[2] * (t3 - off[2]), ctr[2])[..., None]
        w0 = 0 if self.wrist_sign > 0 else 1           # the wrist index of the unflipped angles
        for j, angle in ((3, t4), (5, t6)):
            base = wrap(sg[j] * (angle - off[j]), ctr[j])
            for i, w in enumerate(wr):
                out[..., i, j] = base if w == w0 else np.where(base < ctr[j], base + np.pi,
                                                               base - np.pi)
        for i, w in enumerate(wr):
            out[..., i, 4] = wrap(sg[4] * ((t5 if w == w0 else -t5) - off[4]), ctr[4])
        degenerate = s5 < EXACT_EPS
        if degenerate.any():
            if ref is None:
                ref = ref_array(None, n)
            cols = [4 * s + 2 * e + w for s in sh for e in el for w in wr]
            self._fill_wrist_singular(out, degenerate, ref[:, cols], t5, c1, s1, c23, s23, R, wr)
        q = out.reshape(n, -1, 6)
        return BranchSolutions(q=q, reachable=per_branch(reach, (2, 3), shape),
                               singular_wrist=per_branch(s5 < wrist_tol, 3, shape),
                               singular_elbow=per_branch(sin_abs < elbow_tol, (2, 3), shape),
                               singular_shoulder=per_branch(m < shoulder_tol, (1, 2, 3), shape))

    def _fill_wrist_singular(self, out, degenerate, ref, t5, c1, s1, c23, s23, R, wr) -> None:
        """Where |sin t5| < EXACT_EPS joint 4 is undefined: keep the reference's joint 4 in both
        wrist branches (``wr``: the wrists in ``out``) and give joint 6 the rest of the rotation
        (FK stays exact)."""
        p = self.params
        sg, off, ctr = np.asarray(p.signs), np.asarray(p.offsets), self.centers
        ref = ref.reshape(out.shape)
        idx = np.nonzero(degenerate)           # (pose, shoulder, elbow)
        i, s = idx[0], idx[1]
        cs, ss = c1[i, s], s1[i, s]
        ct, st = c23[idx], s23[idx]
        col = R[i, :, 0]                                      # R e_x, (K, 3)
        u0 = cs * col[:, 0] + ss * col[:, 1]
        v0 = cs * col[:, 1] - ss * col[:, 0]
        x0, y0, z0 = ct * u0 - st * col[:, 2], v0, st * u0 + ct * col[:, 2]   # Rce e_x
        w_base = 0 if self.wrist_sign > 0 else 1
        for k, w in enumerate(wr):
            theta5 = t5[idx] if w == w_base else -t5[idx]
            sel = idx + (np.full(len(i), k),)
            t4 = ref[sel][:, 3] * sg[3] + off[3]
            c4, s4 = np.cos(t4), np.sin(t4)
            c5, sn5 = np.cos(theta5), np.sin(theta5)
            a, b_ = c4 * x0 + s4 * y0, -s4 * x0 + c4 * y0      # Rz(-t4) Rce e_x
            t6 = np.arctan2(b_, c5 * a - sn5 * z0)
            out[sel + (np.full(len(i), 3),)] = wrap(sg[3] * (t4 - off[3]), ctr[3])
            out[sel + (np.full(len(i), 4),)] = wrap(sg[4] * (theta5 - off[4]), ctr[4])
            out[sel + (np.full(len(i), 5),)] = wrap(sg[5] * (t6 - off[5]), ctr[5])

    def branch_of(self, q: np.ndarray) -> np.ndarray:
        """Branch index (0..7) that joint values ``q`` (..., 6) [rad] belong to, shape (...).

        The inverse of :meth:`solve`'s labelling; on a singularity either neighbour may be
        returned.
        """
        p = self.params
        t = np.asarray(q, dtype=float) * p.signs + p.offsets
        t2, t23 = t[..., 1], t[..., 1] + t[..., 2]
        forward = p.a1 + p.c2 * np.sin(t2) + p.a2 * np.cos(t23) + p.c3 * np.sin(t23)
        back = forward < 0
        interior = np.sin(t[..., 2] + math.atan2(p.a2, p.c3))
        down = np.where(back, interior > 0, interior < 0)
        flip = self.wrist_sign * np.sin(t[..., 4]) < 0
        return 4 * back.astype(int) + 2 * down.astype(int) + flip.astype(int)

    def reach(self) -> tuple[float, float]:
        """Nearest and farthest distance [m] of the wrist centre from joint 2's axis."""
        k = math.hypot(self.params.a2, self.params.c3)
        return abs(self.params.c2 - k), self.params.c2 + k

    def shoulder_distance(self, base2flange: np.ndarray) -> np.ndarray:
        """Distance [m] of the wrist centre from joint 2's axis, front and back, (N, 4, 4) → (N, 2)."""
        p = self.params
        w = base2flange[:, :3, 3] - p.c4 * base2flange[:, :3, 2]
        m = np.sqrt(np.maximum(w[:, 0] ** 2 + w[:, 1] ** 2 - p.b * p.b, 0.0))
        r = np.stack([m - p.a1, -m - p.a1], axis=1)
        return np.hypot(r, (w[:, 2] - p.c1)[:, None])
