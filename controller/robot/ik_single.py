"""The closed form for one pose in plain floats: the jog's and the CLI's per-call path.

The maths is :meth:`SphericalWristArm.solve`'s, line for line, without numpy's per-call overhead
on (1, ...) arrays (about ten times faster for a single pose); the tests check that both give
the same answers, singular poses included.
"""

from __future__ import annotations

import math

import numpy as np

from controller.robot.kinematics_closed import (
    EXACT_EPS,
    N_BRANCHES,
    REACH_TOL,
    BranchSolutions,
    SphericalWristArm,
)

_TWO_PI = 2 * math.pi


def _wrap(x: float, center: float) -> float:
    """``x`` in ``[center - pi, center + pi)``."""
    return (x - center + math.pi) % _TWO_PI - math.pi + center


def solve_one(arm: SphericalWristArm, T: np.ndarray, q_ref: np.ndarray | None, wrist_tol: float,
              elbow_tol: float, shoulder_tol: float) -> BranchSolutions:
    """All eight branches of one flange pose ``T`` (4, 4) in the base frame.

    ``q_ref`` is None, (6,) or (8, 6); returns arrays of shape (8, 6) and (8,).
    """
    (R00, R01, R02, px), (R10, R11, R12, py), (R20, R21, R22, pz) = T[:3].tolist()
    ref = None if q_ref is None else np.broadcast_to(np.asarray(q_ref, dtype=float), (N_BRANCHES, 6))
    off = arm.offset.tolist()
    ctr = arm.centers.tolist()
    a1, d1, a2, a3, d4, d6 = arm.a1, arm.d1, arm.a2, arm.a3, arm.d4, arm.d6  # Python floats
    wx, wy, wz = px - d6 * R02, py - d6 * R12, pz - d6 * R22
    rho = math.hypot(wx, wy)
    L3 = math.hypot(a3, d4)
    psi = math.atan2(d4, a3)
    h = wz - d1

    q = np.empty((2, 2, 2, 6))
    reach = np.empty((2, 2, 2), dtype=bool)
    wrist = np.empty((2, 2, 2), dtype=bool)
    elbow = np.empty((2, 2, 2), dtype=bool)
    t1f = math.atan2(wy, wx)
    for s in (0, 1):
        if rho < EXACT_EPS:
            t1 = (0.0 if ref is None else float(ref[4 * s, 0])) + off[0]
            c1, s1 = math.cos(t1), math.sin(t1)
        else:
            t1 = t1f if s == 0 else (t1f + math.pi if t1f < 0 else t1f - math.pi)
            c1, s1 = wx / rho, wy / rho
            if s == 1:
                c1, s1 = -c1, -s1
        r = c1 * wx + s1 * wy - a1
        D = (r * r + h * h - a2 * a2 - L3 * L3) / (2 * a2 * L3)
        reach[s] = abs(D) <= 1.0 + REACH_TOL
        Dc = min(1.0, max(-1.0, D))
        sin_abs = math.sqrt(1.0 - Dc * Dc)
        elbow[s] = sin_abs < elbow_tol
        a = math.atan2(sin_abs, Dc)
        b = math.atan2(L3 * sin_abs, a2 + L3 * Dc)
        gamma = math.atan2(h, r)
        u0 = c1 * R00 + s1 * R10
        u2 = c1 * R02 + s1 * R12
        r21 = s1 * R00 - c1 * R10
        r23 = s1 * R02 - c1 * R12
        for e in (0, 1):
            sign = (-1.0, 1.0)[e] if s == 0 else (1.0, -1.0)[e]
            t3 = psi + sign * a
            t2 = gamma - sign * b
            t23 = gamma + psi + sign * (a - b)
            c23, s23 = math.cos(t23), math.sin(t23)
            r11 = c23 * u0 + s23 * R20
            r31 = s23 * u0 - c23 * R20
            r13 = c23 * u2 + s23 * R22
            r33 = s23 * u2 - c23 * R22
            s5 = math.hypot(r13, r23)
            t5 = math.atan2(s5, r33)
            wrist[s, e] = s5 < wrist_tol
            for w in (0, 1):
                row = q[s, e, w]
                row[0] = _wrap(t1 - off[0], ctr[0])
                row[1] = _wrap(t2 - off[1], ctr[1])
                row[2] = _wrap(t3 - off[2], ctr[2])
                theta5 = t5 if w == 0 else -t5
                if s5 < EXACT_EPS:  # joint 4 undefined: keep the reference's, joint 6 the rest
                    t4 = (0.0 if ref is None else float(ref[4 * s + 2 * e + w, 3])) + off[3]
                    c4, s4 = math.cos(t4), math.sin(t4)
                    c5, sn5 = math.cos(theta5), math.sin(theta5)
                    t6 = math.atan2(-s4 * r11 + c4 * r21, c4 * c5 * r11 + s4 * c5 * r21 - sn5 * r31)
                else:
                    t4 = math.atan2(r23, r13)
                    t6 = math.atan2(r13 * r21 - r23 * r11, r33 * (r13 * r11 + r23 * r21) - s5 * s5 * r31)
                    if w == 1:
                        t4 += math.pi
                        t6 += math.pi
                row[3] = _wrap(t4 - off[3], ctr[3])
                row[4] = _wrap(theta5 - off[4], ctr[4])
                row[5] = _wrap(t6 - off[5], ctr[5])
    shoulder = np.full(N_BRANCHES, rho < shoulder_tol)
    return BranchSolutions(q=q.reshape(N_BRANCHES, 6), reachable=reach.reshape(N_BRANCHES),
                           singular_wrist=wrist.reshape(N_BRANCHES),
                           singular_elbow=elbow.reshape(N_BRANCHES), singular_shoulder=shoulder)
