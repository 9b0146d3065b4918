"""The UR closed form for one pose in plain floats: the jog's and the CLI's per-call path.

The maths is :meth:`URArm.solve <controller.robot.ur.URArm.solve>`'s, line for line, without
numpy's per-call overhead on (1, ...) arrays; the tests check that both give the same answers,
singular and unreachable poses included.
"""

from __future__ import annotations

import math

import numpy as np

from controller.robot.kinematics_closed import EXACT_EPS, N_BRANCHES, REACH_TOL, BranchSolutions
from controller.robot.ur import URArm

_TWO_PI = 2 * math.pi


def _wrap(x: float, center: float) -> float:
    """``x`` in ``[center - pi, center + pi)``."""
    return (x - center + math.pi) % _TWO_PI - math.pi + center


def solve_one_ur(arm: URArm, T: np.ndarray, q_ref: np.ndarray | None, wrist_tol: float,
                 elbow_tol: float, shoulder_tol: float) -> BranchSolutions:
    """All eight branches of one flange pose ``T`` (4, 4) in the base frame.

    ``q_ref`` is None, (6,) or (8, 6); returns arrays of shape (8, 6) and (8,).
    """
    (X0, Y0, Z0, P0), (X1, Y1, Z1, P1), (X2, Y2, Z2, P2) = T[:3].tolist()
    ref = None if q_ref is None else np.broadcast_to(np.asarray(q_ref, dtype=float), (N_BRANCHES, 6))
    off, ctr = arm.offset.tolist(), arm.centers.tolist()
    d1, a2, a3, L, d5, d6 = arm.d1, arm.a2, arm.a3, arm.lateral, arm.d5, arm.d6
    wx, wy = P0 - d6 * Z0, P1 - d6 * Z1
    rho2 = wx * wx + wy * wy
    m = math.sqrt(max(rho2 - L * L, 0.0))
    lateral_ok = rho2 >= L * L - REACH_TOL
    phi, beta = math.atan2(wy, wx), math.atan2(L, m)
    k = -1.0 if a2 * a3 > 0 else 1.0
    q = np.empty((2, 2, 2, 6))
    reach = np.empty((2, 2, 2), dtype=bool)
    wrist = np.empty((2, 2, 2), dtype=bool)
    elbow = np.empty((2, 2, 2), dtype=bool)
    for s in (0, 1):
        t1 = phi + beta if s == 0 else phi + math.pi - beta
        c1, s1 = math.cos(t1), math.sin(t1)
        c5 = ((P0 * s1 - P1 * c1) - L) / d6
        reach5 = abs(c5) <= 1 + REACH_TOL
        c5 = min(1.0, max(-1.0, c5))
        s5a = math.sqrt(1.0 - c5 * c5)
        wrist[s] = s5a < wrist_tol
        ux, uy = X0 * s1 - X1 * c1, Y0 * s1 - Y1 * c1
        for w in (0, 1):
            s5 = s5a if w == 0 else -s5a
            t5 = math.atan2(s5, c5)
            if s5a < EXACT_EPS:   # joint 6 parallel to joints 2-4: it keeps the reference
                t6 = (0.0 if ref is None else float(ref[4 * s + w, 5])) + off[5]
            else:
                sgn = 1.0 if s5 >= 0 else -1.0
                t6 = math.atan2(-uy * sgn, ux * sgn)
            c6, sn6 = math.cos(t6), math.sin(t6)
            o4x = P0 + d5 * (sn6 * X0 + c6 * Y0) - d6 * Z0
            o4y = P1 + d5 * (sn6 * X1 + c6 * Y1) - d6 * Z1
            o4z = P2 + d5 * (sn6 * X2 + c6 * Y2) - d6 * Z2
            x4x = c5 * c6 * X0 - c5 * sn6 * Y0 - s5 * Z0
            x4y = c5 * c6 * X1 - c5 * sn6 * Y1 - s5 * Z1
            x4z = c5 * c6 * X2 - c5 * sn6 * Y2 - s5 * Z2
            px, py = c1 * o4x + s1 * o4y, o4z - d1
            t234 = math.atan2(x4z, c1 * x4x + s1 * x4y)
            D = (px * px + py * py - a2 * a2 - a3 * a3) / (2 * a2 * a3)
            ok = abs(D) <= 1 + REACH_TOL and reach5 and lateral_ok
            Dc = min(1.0, max(-1.0, D))
            sin_abs = math.sqrt(1.0 - Dc * Dc)
            gamma = math.atan2(py, px)
            for e in (0, 1):
                sigma = k * ((1.0, -1.0)[e] if s == 0 else (-1.0, 1.0)[e])
                t3 = sigma * math.atan2(sin_abs, Dc)
                t2 = gamma - math.atan2(a3 * math.sin(t3), a2 + a3 * math.cos(t3))
                row = q[s, e, w]
                for j, t in enumerate((t1, t2, t3, t234 - t2 - t3, t5, t6)):
                    row[j] = _wrap(t - off[j], ctr[j])
                reach[s, e, w] = ok
                elbow[s, e, w] = sin_abs < elbow_tol
    shoulder = np.full(N_BRANCHES, m < shoulder_tol)
    return BranchSolutions(q=q.reshape(N_BRANCHES, 6), reachable=reach.reshape(N_BRANCHES),
                           singular_wrist=wrist.reshape(N_BRANCHES),
                           singular_elbow=elbow.reshape(N_BRANCHES), singular_shoulder=shoulder)
