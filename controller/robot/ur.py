"""Closed-form IK of the arms with three parallel axes and an offset wrist (Universal Robots).

The class, in standard DH (Formula 55), is UR's own table: ``alpha = (90, 0, 0, 90, -90, 0)
deg``, ``a1 = a4 = a5 = a6 = 0``; ``d1``, ``a2``, ``a3``, the sideways offset ``L = d2 + d3 + d4``
(joints 2, 3 and 4 are parallel, so their offsets along those axes add), ``d5`` and ``d6`` free.
The solution is the one of Hawkins, *Analytic Inverse Kinematics for the Universal Robots UR-5/
UR-10 Arms* (2013), derived here from the DH rows: joint 1 from the sideways offset of the
point ``d6`` behind the flange, joint 5 from the flange's height along joint 2's axis, joint 6
from how the flange is turned about it, and joints 2-4 as a planar three-link arm.

Branches keep the index of :mod:`controller.robot.kinematics_closed`: front means the wrist
point (``d6`` behind the flange) is on the side of joint 1's axis that joint 1's x axis points
to, up that the elbow lies above the shoulder-to-wrist line there, no flip that ``sin`` of joint
5's DH angle is ``>= 0``. Where ``sin theta5 ~ 0`` (joint 6 parallel to joints 2-4) joint 6
keeps the reference ``q_ref[5]`` and joints 2-4 take the rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controller.errors import KinematicsError
from controller.robot.kinematics_closed import (
    ELBOW_TOL,
    EXACT_EPS,
    N_BRANCHES,
    REACH_TOL,
    SHOULDER_TOL,
    WRIST_TOL,
    BranchSolutions,
    check_dh_entries,
    per_branch,
    ref_array,
    wrap,
)

_ALPHA = tuple(np.radians([90.0, 0.0, 0.0, 90.0, -90.0, 0.0]))
_ZERO = (("a", (0, 3, 4, 5)),)
_SIGMA = np.array([[1.0, -1.0], [-1.0, 1.0]])


@dataclass(frozen=True)
class URArm:
    """A UR-class arm's closed form: DH lengths [m], DH offsets and joint windows [rad]."""

    d1: float
    a2: float
    a3: float
    lateral: float
    d5: float
    d6: float
    offset: np.ndarray
    centers: np.ndarray
    family = "ur"

    @classmethod
    def from_dh(cls, dh: np.ndarray, centers: np.ndarray | None = None) -> "URArm":
        """The closed form of DH rows (6, 4) [m, rad], or a :class:`KinematicsError` naming the
        first DH entry outside the class."""
        dh = np.asarray(dh, dtype=float)
        check_dh_entries(dh, _ALPHA, _ZERO, "three parallel axes, offset wrist")
        a, _, d, offset = dh.T
        if abs(a[1]) < 1e-9 or abs(a[2]) < 1e-9 or abs(d[5]) < 1e-9:
            raise KinematicsError("dh[1].a, dh[2].a and dh[5].d must be non-zero for the UR closed form")
        return cls(d1=float(d[0]), a2=float(a[1]), a3=float(a[2]), lateral=float(d[1] + d[2] + d[3]),
                   d5=float(d[4]), d6=float(d[5]), offset=offset.copy(),
                   centers=np.zeros(6) if centers is None else np.asarray(centers, float).copy())

    @property
    def description(self) -> str:
        """One line naming the family and its parameters (mm, deg)."""
        lengths = ", ".join(f"{k} {getattr(self, k) * 1e3:.6g}"
                            for k in ("d1", "a2", "a3", "lateral", "d5", "d6"))
        return (f"UR closed form (three parallel axes, offset wrist): {lengths} mm; offsets "
                f"({', '.join(f'{math.degrees(o):.6g}' for o in self.offset)}) deg")

    def solve(self, base2flange: np.ndarray, q_ref: np.ndarray | None = None, *,
              wrist_tol: float = WRIST_TOL, elbow_tol: float = ELBOW_TOL,
              shoulder_tol: float = SHOULDER_TOL) -> BranchSolutions:
        """All eight branches for N flange poses in the base frame, (N, 4, 4) → (N, 8, 6).

        ``q_ref`` (6,), (N, 6) or (N, 8, 6) [rad] is read only for joint 6 where ``sin theta5``
        is below :data:`EXACT_EPS`. Flags as for the OPW solver: the wrist when ``|sin theta5|
        < wrist_tol``, the elbow when the planar arm is stretched or folded, the shoulder when
        the wrist point is within ``shoulder_tol`` of where front and back meet.
        """
        T = base2flange
        n = T.shape[0]
        off, ctr = self.offset, self.centers
        X, Y, Z, P = (T[:, :3, j] for j in range(4))
        wx = P[:, 0] - self.d6 * Z[:, 0]
        wy = P[:, 1] - self.d6 * Z[:, 1]
        rho2 = wx * wx + wy * wy
        L = self.lateral
        m = np.sqrt(np.maximum(rho2 - L * L, 0.0))
        lateral_ok = rho2 >= L * L - REACH_TOL
        phi = np.arctan2(wy, wx)
        beta = np.arctan2(L, m)
        t1 = np.stack([phi + beta, phi + np.pi - beta], axis=1)  # (N, 2)
        c1, s1 = np.cos(t1), np.sin(t1)
        # z1 = (s1, -c1, 0): joint 2's axis; cos theta5 is the flange axis along it.
        c5 = ((P[:, 0, None] * s1 - P[:, 1, None] * c1) - L) / self.d6
        reach5 = np.abs(c5) <= 1 + REACH_TOL
        c5 = np.clip(c5, -1.0, 1.0)
        s5a = np.sqrt(1.0 - c5 * c5)
        t5 = np.stack([np.arctan2(s5a, c5), np.arctan2(-s5a, c5)], axis=2)  # (N, 2, 2) s, w
        s5 = np.stack([s5a, -s5a], axis=2)
        ux = (X[:, 0, None] * s1 - X[:, 1, None] * c1)[:, :, None]
        uy = (Y[:, 0, None] * s1 - Y[:, 1, None] * c1)[:, :, None]
        sgn = np.where(s5 >= 0, 1.0, -1.0)
        t6 = np.arctan2(-uy * sgn, ux * sgn)
        degenerate = np.broadcast_to(s5a[:, :, None] < EXACT_EPS, t6.shape)
        ref = ref_array(q_ref, n) if (q_ref is not None or degenerate.any()) else None
        if degenerate.any():
            r6 = ref.reshape(n, 2, 2, 2, 6)[:, :, 0, :, 5] + off[5]  # (N, 2, 2) s, w
            t6 = np.where(degenerate, r6, t6)
        c6, sn6 = np.cos(t6), np.sin(t6)
        # Frame 4's origin and x axis (N, 2, 2, 3), then in joint 2's plane (x1, z0).
        o4 = (P[:, None, None, :] + self.d5 * (sn6[..., None] * X[:, None, None, :]
                                               + c6[..., None] * Y[:, None, None, :])
              - self.d6 * Z[:, None, None, :])
        x4 = ((c5[:, :, None] * c6)[..., None] * X[:, None, None, :]
              - (c5[:, :, None] * sn6)[..., None] * Y[:, None, None, :]
              - s5[..., None] * Z[:, None, None, :])
        cc, ss = c1[:, :, None], s1[:, :, None]
        px = cc * o4[..., 0] + ss * o4[..., 1]
        py = o4[..., 2] - self.d1
        t234 = np.arctan2(x4[..., 2], cc * x4[..., 0] + ss * x4[..., 1])
        D = (px * px + py * py - self.a2 ** 2 - self.a3 ** 2) / (2 * self.a2 * self.a3)
        reach = (np.abs(D) <= 1 + REACH_TOL) & reach5[:, :, None] & lateral_ok[:, None, None]
        Dc = np.clip(D, -1.0, 1.0)
        sin_abs = np.sqrt(1.0 - Dc * Dc)
        k = -1.0 if self.a2 * self.a3 > 0 else 1.0
        sigma = k * _SIGMA[None, :, :, None]                       # (1, s, e, 1)
        t3 = sigma * np.arctan2(sin_abs, Dc)[:, :, None, :]        # (N, s, e, w)
        t2 = (np.arctan2(py, px)[:, :, None, :]
              - np.arctan2(self.a3 * np.sin(t3), self.a2 + self.a3 * np.cos(t3)))
        t4 = t234[:, :, None, :] - t2 - t3

        out = np.empty((n, 2, 2, 2, 6))
        out[..., 0] = wrap(t1 - off[0], ctr[0])[:, :, None, None]
        out[..., 1] = wrap(t2 - off[1], ctr[1])
        out[..., 2] = wrap(t3 - off[2], ctr[2])
        out[..., 3] = wrap(t4 - off[3], ctr[3])
        out[..., 4] = wrap(t5 - off[4], ctr[4])[:, :, None, :]
        out[..., 5] = wrap(t6 - off[5], ctr[5])[:, :, None, :]
        shape = (n, 2, 2, 2)
        return BranchSolutions(
            q=out.reshape(n, N_BRANCHES, 6),
            reachable=np.broadcast_to(reach[:, :, None, :], shape).reshape(n, N_BRANCHES),
            singular_wrist=per_branch(s5a < wrist_tol, (2, 3), shape),
            singular_elbow=np.broadcast_to((sin_abs < elbow_tol)[:, :, None, :], shape).reshape(n, N_BRANCHES),
            singular_shoulder=per_branch(m < shoulder_tol, (1, 2, 3), shape))

    def branch_of(self, q: np.ndarray) -> np.ndarray:
        """Branch index (0..7) of joint values ``q`` (..., 6) [rad], shape (...)."""
        t = np.asarray(q, dtype=float) + self.offset
        t2, t23, t234 = t[..., 1], t[..., 1] + t[..., 2], t[..., 1] + t[..., 2] + t[..., 3]
        forward = self.a2 * np.cos(t2) + self.a3 * np.cos(t23) + self.d5 * np.sin(t234)
        back = forward < 0
        k = -1.0 if self.a2 * self.a3 > 0 else 1.0
        interior = k * np.sin(t[..., 2])
        down = np.where(back, interior > 0, interior < 0)
        flip = np.sin(t[..., 4]) < 0
        return 4 * back.astype(int) + 2 * down.astype(int) + flip.astype(int)

    def reach(self) -> tuple[float, float]:
        """Nearest and farthest distance [m] of joint 5's axis point from joint 2's axis."""
        return abs(abs(self.a2) - abs(self.a3)), abs(self.a2) + abs(self.a3)

    def shoulder_distance(self, base2flange: np.ndarray) -> np.ndarray:
        """Distance [m] of the wrist point (``d6`` behind the flange) from the shoulder, (N, 2)."""
        w = base2flange[:, :3, 3] - self.d6 * base2flange[:, :3, 2]
        m = np.sqrt(np.maximum(w[:, 0] ** 2 + w[:, 1] ** 2 - self.lateral ** 2, 0.0))
        return np.hypot(np.stack([m, -m], axis=1), (w[:, 2] - self.d1)[:, None])

