"""The one-profile fast path of :func:`controller.motion.scurve.plan_scurve`, in plain floats.

Same mathematics as the vectorised planner in :mod:`controller.motion.scurve` (closed-form
rest-to-rest regimes; Newton in ``x = sqrt(vc - max(v0, v1))`` otherwise), without numpy's
per-call overhead, so one profile plans in microseconds. It handles only valid, feasible
requests and returns None for anything else, letting the vectorised path raise the error
with its full message (tests check both paths give the same profiles).
"""

from __future__ import annotations

import math


def _phase(dv: float, a: float, J: float):
    dv = abs(dv)
    if dv >= a * a / J:
        tj = a / J
        tc = max(dv / a - tj, 0.0)
        return tj, tc, 2.0 * tj + tc, True
    tj = math.sqrt(dv / J)
    return tj, 0.0, 2.0 * tj, False


def _distance(x: float, lo: float, v0: float, v1: float, a: float, J: float):
    """D(x) and dD/dx with vc = lo + x² (see scurve._distance_in_x)."""
    x2 = x * x
    vc = lo + x2
    D, slope = 0.0, 0.0
    for c, vb in ((lo - v0, v0), (lo - v1, v1)):
        dv = c + x2
        _, _, T, full = _phase(dv, a, J)
        D += 0.5 * (vb + vc) * T
        if full:
            dT = 2.0 * x / a
        elif dv > 0:
            dT = 2.0 * x / math.sqrt(J * dv)
        else:
            dT = 2.0 / math.sqrt(J)
        slope += 0.5 * T * 2.0 * x + 0.5 * (vc + vb) * dT
    return D, slope


def _peak(s: float, v0: float, v1: float, v: float, a: float, J: float):
    """(vc, vc - v0, vc - v1) or None if the distance is too short."""
    if v0 == 0.0 and v1 == 0.0:
        if v >= a * a / J:
            if s >= v * v / a + v * a / J:
                vc = v
            elif s >= 2.0 * a ** 3 / J ** 2:
                vc = 0.5 * a * (math.sqrt(a * a / (J * J) + 4.0 * s / a) - a / J)
            else:
                vc = math.cbrt(s * s * J / 4.0)
        elif s >= 2.0 * v * math.sqrt(v / J):
            vc = v
        else:
            vc = math.cbrt(s * s * J / 4.0)
        return vc, vc, vc
    lo = max(v0, v1)
    D_hi = 0.5 * (v0 + v) * _phase(v - v0, a, J)[2] + 0.5 * (v + v1) * _phase(v - v1, a, J)[2]
    if D_hi <= s:
        return v, v - v0, v - v1
    xl, xh = 0.0, math.sqrt(v - lo)
    c0 = -(v0 * v0 + v1 * v1) / (2 * a) + (v0 + v1) * a / (2 * J) - s
    bq = a / J
    vq = 0.5 * a * (-bq + math.sqrt(max(bq * bq - 4.0 * c0 / a, 0.0)))
    xq = math.sqrt(max(vq - lo, 0.0))
    x = xq if xl < xq < xh else 0.5 * (xl + xh)
    for _ in range(100):
        D, slope = _distance(x, lo, v0, v1, a, J)
        f = D - s
        if f <= 0:
            xl = x
        else:
            xh = x
        xn = x - f / slope if slope > 0 and math.isfinite(slope) else math.nan
        if not (xl < xn < xh):
            xn = 0.5 * (xl + xh)
        done = abs(xn - x) <= 4e-16 * abs(x) or xh - xl <= 4e-16 * xh or f == 0
        x = xn
        if done:
            break
    for k in range(12):
        D, _ = _distance(x, lo, v0, v1, a, J)
        if D <= s:
            break
        x = max(x * (1.0 - 2.0 ** k * 2.2e-16), xl)
    if D > s:
        x = xl
    x2 = x * x
    return lo + x2, (lo - v0) + x2, (lo - v1) + x2


def plan_one(s: float, v: float, a: float, J: float, v0: float, v1: float, rel: float,
             dist_rel: float):
    """Segments of one profile along the direction of motion, or None to use the slow path.

    Inputs are the magnitudes the vectorised planner uses (s >= 0, 0 <= v0, v1). Returns
    ``(vc, durations[7], jerks[7], starts[8][3], a_reached)``.
    """
    vals = (s, v, a, J, v0, v1)
    if not all(math.isfinite(x) for x in vals) or min(v, a, J) <= 0 or min(s, v0, v1) < 0:
        return None
    if v0 > v * (1.0 + rel) or v1 > v * (1.0 + rel):
        return None
    v0, v1 = min(v0, v), min(v1, v)
    if not (v0 == 0.0 and v1 == 0.0):
        lo = max(v0, v1)
        need = 0.5 * (v0 + lo) * _phase(lo - v0, a, J)[2] + 0.5 * (lo + v1) * _phase(lo - v1, a, J)[2]
        if s < need * (1.0 - dist_rel) - 1e-15:
            return None
    vc, dv1, dv2 = _peak(s, v0, v1, v, a, J)
    tj1, tc1, T1, full1 = _phase(dv1, a, J)
    tj2, tc2, T2, full2 = _phase(dv2, a, J)
    D = 0.5 * (v0 + vc) * T1 + 0.5 * (vc + v1) * T2
    tv = max((s - D) / vc, 0.0) if vc > 0 else 0.0
    j1 = J if dv1 >= 0 else -J
    j2 = J if dv2 <= 0 else -J
    durations = [tj1, tc1, tj1, tv, tj2, tc2, tj2]
    jerks = [j1, 0.0, -j1, 0.0, j2, 0.0, -j2]
    starts = []
    p, vel, acc = 0.0, v0, 0.0
    for T, j in zip(durations, jerks):
        starts.append((p, vel, acc))
        p = p + T * (vel + T * (acc / 2.0 + T * j / 6.0))
        vel = vel + T * (acc + T * j / 2.0)
        acc = acc + T * j
    starts.append((p, v1, 0.0))
    return vc, durations, jerks, starts, full1 or full2
