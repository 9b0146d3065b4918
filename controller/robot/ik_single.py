"""The OPW closed form for one pose in plain floats: the jog's and the CLI's per-call path.

The maths is :meth:`OPWArm.solve <controller.robot.opw.OPWArm.solve>`'s, line for line, without
numpy's per-call overhead on (1, ...) arrays (about ten times faster for a single pose); the
tests check that both give the same answers, singular poses included.
"""

from __future__ import annotations

import math

import numpy as np

from controller.robot.kinematics_closed import EXACT_EPS, N_BRANCHES, REACH_TOL, BranchSolutions
from controller.robot.opw import OPWArm

_TWO_PI = 2 * math.pi


def _wrap(x: float, center: float) -> float:
    """``x`` in ``[center - pi, center + pi)``."""
    return (x - center + math.pi) % _TWO_PI - math.pi + center


def solve_one(arm: OPWArm, T: np.ndarray, q_ref: np.ndarray | None, wrist_tol: float,
              elbow_tol: float, shoulder_tol: float) -> BranchSolutions:
    """All eight branches of one flange pose ``T`` (4, 4) in the base frame.

    ``q_ref`` is None, (6,) or (8, 6); returns arrays of shape (8, 6) and (8,).
    """
    (R00, _, R02, px), (R10, _, R12, py), (R20, _, R22, pz) = T[:3].tolist()
    ref = None if q_ref is None else np.broadcast_to(np.asarray(q_ref, dtype=float), (N_BRANCHES, 6))
    p = arm.params
    sg, off, ctr = p.signs, p.offsets, arm.centers.tolist()
    a1, a2, b, c1, c2, c3, c4 = p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4
    cx, cy, cz = px - c4 * R02, py - c4 * R12, pz - c4 * R22
    rho2 = cx * cx + cy * cy
    m = math.sqrt(max(rho2 - b * b, 0.0))
    lateral_ok = rho2 >= b * b - REACH_TOL
    phi, beta = math.atan2(cy, cx), math.atan2(b, m)
    k, psi = math.hypot(a2, c3), math.atan2(a2, c3)
    h = cz - c1
    w0 = 0 if arm.wrist_sign > 0 else 1

    q = np.empty((2, 2, 2, 6))
    reach = np.empty((2, 2, 2), dtype=bool)
    wrist = np.empty((2, 2, 2), dtype=bool)
    elbow = np.empty((2, 2, 2), dtype=bool)
    for s in (0, 1):
        if rho2 < EXACT_EPS * EXACT_EPS:  # on joint 1's axis: joint 1 keeps the reference
            t1 = (0.0 if ref is None else float(ref[4 * s, 0])) * sg[0] + off[0]
        else:
            t1 = phi - beta if s == 0 else phi + beta - math.pi
        cs, ss = math.cos(t1), math.sin(t1)
        xr = cs * cx + ss * cy - a1
        D = (xr * xr + h * h - c2 * c2 - k * k) / (2 * c2 * k)
        reach[s] = abs(D) <= 1.0 + REACH_TOL and lateral_ok
        Dc = min(1.0, max(-1.0, D))
        sin_abs = math.sqrt(1.0 - Dc * Dc)
        elbow[s] = sin_abs < elbow_tol
        a = math.atan2(sin_abs, Dc)
        bb = math.atan2(k * sin_abs, c2 + k * Dc)
        gamma = math.atan2(xr, h)
        u0, u2 = cs * R00 + ss * R10, cs * R02 + ss * R12
        v0, v2 = cs * R10 - ss * R00, cs * R12 - ss * R02
        for e in (0, 1):
            sigma = (1.0, -1.0)[e] if s == 0 else (-1.0, 1.0)[e]
            t2 = gamma - sigma * bb
            t3 = sigma * a - psi
            t23 = t2 + t3
            c23, s23 = math.cos(t23), math.sin(t23)
            r02, r22 = c23 * u2 - s23 * R22, s23 * u2 + c23 * R22
            r00, r20 = c23 * u0 - s23 * R20, s23 * u0 + c23 * R20
            s5 = math.hypot(r02, v2)
            t5 = math.atan2(s5, r22)
            wrist[s, e] = s5 < wrist_tol
            for flip in (0, 1):
                w = w0 ^ flip
                row = q[s, e, w]
                row[0] = _wrap(sg[0] * (t1 - off[0]), ctr[0])
                row[1] = _wrap(sg[1] * (t2 - off[1]), ctr[1])
                row[2] = _wrap(sg[2] * (t3 - off[2]), ctr[2])
                theta5 = t5 if flip == 0 else -t5
                if s5 < EXACT_EPS:  # joint 4 undefined: keep the reference's, joint 6 the rest
                    t4 = (0.0 if ref is None else float(ref[4 * s + 2 * e + w, 3])) * sg[3] + off[3]
                    c4_, s4_ = math.cos(t4), math.sin(t4)
                    xa, ya = c4_ * r00 + s4_ * v0, -s4_ * r00 + c4_ * v0
                    t6 = math.atan2(ya, math.cos(theta5) * xa - math.sin(theta5) * r20)
                else:
                    t4 = math.atan2(v2, r02)
                    t6 = math.atan2(r02 * v0 - v2 * r00, r22 * (r02 * r00 + v2 * v0) - s5 * s5 * r20)
                    if flip == 1:
                        t4 += math.pi
                        t6 += math.pi
                row[3] = _wrap(sg[3] * (t4 - off[3]), ctr[3])
                row[4] = _wrap(sg[4] * (theta5 - off[4]), ctr[4])
                row[5] = _wrap(sg[5] * (t6 - off[5]), ctr[5])
    shoulder = np.full(N_BRANCHES, m < shoulder_tol)
    return BranchSolutions(q=q.reshape(N_BRANCHES, 6), reachable=reach.reshape(N_BRANCHES),
                           singular_wrist=wrist.reshape(N_BRANCHES),
                           singular_elbow=elbow.reshape(N_BRANCHES), singular_shoulder=shoulder)
