"""Vectorised mathematics of the seven-segment S-curve (used by :mod:`controller.motion.scurve`).

Every function works on (N,) arrays of magnitudes along the direction of motion: distance
``s >= 0``, boundary speeds ``0 <= v0, v1 <= v``, limits ``v, a, J > 0``. A profile is
v0 → vc (a monotone speed change: a symmetric jerk pulse), cruise at vc, vc → v1.
"""

from __future__ import annotations

import numpy as np

from controller.errors import ScurveInfeasibleError

_NEWTON_MAX_ITER = 100


def phase(dv: np.ndarray, a: np.ndarray, J: np.ndarray):
    """A monotone speed change by ``|dv|`` with zero end accelerations.

    Returns ``(tj, tc, T, full)``: jerk-pulse duration, constant-acceleration duration, total
    duration ``2 tj + tc`` [s] and whether ``a`` is reached (``|dv| >= a²/J``).
    """
    dv = np.abs(dv)
    full = dv >= a * a / J
    tj = np.where(full, a / J, np.sqrt(dv / J))
    tc = np.where(full, np.maximum(dv / a - a / J, 0.0), 0.0)
    return tj, tc, 2.0 * tj + tc, full


def change_distance(vc, v0, v1, a, J, dv1=None, dv2=None):
    """Distance [m] of the two speed changes v0 → vc → v1 (a symmetric pulse covers (vs+ve)/2 T).

    ``dv1 = vc - v0`` and ``dv2 = vc - v1`` may be given when known more precisely than the
    differences (near ``vc = v0`` the distance grows like sqrt(dv), so one rounding of vc
    would cost ~1e-8 of the distance).
    """
    _, _, T1, _ = phase(vc - v0 if dv1 is None else dv1, a, J)
    _, _, T2, _ = phase(vc - v1 if dv2 is None else dv2, a, J)
    return 0.5 * (v0 + vc) * T1 + 0.5 * (vc + v1) * T2, T1, T2


def rest_peak(s, v, a, J):
    """Closed-form peak speed and regime index of rest-to-rest profiles (corrected conditions)."""
    a_limited = v >= a * a / J
    s1 = v * v / (2.0 * a) + v * a / (2.0 * J)
    s2 = a ** 3 / J ** 2
    v_only_min = 2.0 * v * np.sqrt(v / J)
    regime = np.select(
        [a_limited & (s >= 2.0 * s1),
         ~a_limited & (s >= v_only_min),
         a_limited & (s >= 2.0 * s2)],
        [0, 1, 2], default=3)
    with np.errstate(invalid="ignore"):
        vc_a = 0.5 * a * (np.sqrt(a * a / (J * J) + 4.0 * s / a) - a / J)
    vc_n = np.cbrt(s * s * J / 4.0)
    vc = np.choose(regime, [v, v, vc_a, vc_n])
    return vc, regime


def distance_in_x(x, lo, v0, v1, a, J):
    """``D`` and ``dD/dx`` with ``vc = lo + x²``, ``lo = max(v0, v1)``: smooth at x = 0."""
    x2 = x * x
    vc = lo + x2
    c0, c1 = lo - v0, lo - v1           # >= 0, and one of them is exactly 0
    D, T1, T2 = change_distance(vc, v0, v1, a, J, c0 + x2, c1 + x2)
    slope = 0.5 * (T1 + T2) * 2.0 * x
    for c, vb in ((c0, v0), (c1, v1)):
        dv = c + x2
        full = dv >= a * a / J
        with np.errstate(divide="ignore", invalid="ignore"):
            partial = np.where(dv > 0, 2.0 * x / np.sqrt(J * dv), 2.0 / np.sqrt(J))
        slope = slope + 0.5 * (vc + vb) * np.where(full, 2.0 * x / a, partial)
    return D, slope


def general_peak(s, v0, v1, v, a, J):
    """Peak speed solving ``D(vc) = s`` on [max(v0, v1), v_max], as ``(vc, vc - v0, vc - v1)``.

    Solved for ``x = sqrt(vc - max(v0, v1))`` by safeguarded Newton (vectorised): D is smooth in
    x where it has an infinite slope in vc, so the root is found to rounding in D, not in vc.
    """
    lo = np.maximum(v0, v1)
    x_hi = np.sqrt(v - lo)
    D_hi, _, _ = change_distance(v, v0, v1, a, J)
    cruise = D_hi <= s
    x = np.where(cruise, x_hi, 0.0)
    todo = np.nonzero(~cruise)[0]
    if todo.size:
        s_, v0_, v1_, a_, J_, lo_c = s[todo], v0[todo], v1[todo], a[todo], J[todo], lo[todo]
        xl, xh = np.zeros(todo.size), x_hi[todo].copy()
        # start from the closed form that holds when both changes reach a (a quadratic in vc)
        c0 = -(v0_ ** 2 + v1_ ** 2) / (2 * a_) + (v0_ + v1_) * a_ / (2 * J_) - s_
        bq = a_ / J_
        vq = 0.5 * a_ * (-bq + np.sqrt(np.maximum(bq * bq - 4.0 * c0 / a_, 0.0)))
        xq = np.sqrt(np.maximum(vq - lo_c, 0.0))
        xx = np.where((xq > xl) & (xq < xh), xq, 0.5 * (xl + xh))
        act = np.arange(todo.size)                      # rows still iterating
        for _ in range(_NEWTON_MAX_ITER):
            xa, la, ha = xx[act], xl[act], xh[act]
            D, slope = distance_in_x(xa, lo_c[act], v0_[act], v1_[act], a_[act], J_[act])
            f = D - s_[act]
            la = np.where(f <= 0, xa, la)
            ha = np.where(f > 0, xa, ha)
            with np.errstate(divide="ignore", invalid="ignore"):
                xn = xa - f / slope
            bad = ~np.isfinite(xn) | (xn <= la) | (xn >= ha)
            xn = np.where(bad, 0.5 * (la + ha), xn)
            done = (np.abs(xn - xa) <= 4e-16 * np.abs(xa)) | (ha - la <= 4e-16 * ha) | (f == 0)
            xx[act], xl[act], xh[act] = xn, la, ha
            act = act[~done]
            if act.size == 0:
                break
        # never overshoot the distance: step down by a few ulps where rounding left D > s
        for k in range(12):
            D, _ = distance_in_x(xx, lo_c, v0_, v1_, a_, J_)
            over = D > s_
            if not np.any(over):
                break
            xx = np.where(over, np.maximum(xx * (1.0 - 2.0 ** k * 2.2e-16), xl), xx)
        x[todo] = np.where(D <= s_, xx, xl)
    x2 = x * x
    vc = np.where(cruise, v, lo + x2)
    dv1 = np.where(cruise, v - v0, (lo - v0) + x2)
    dv2 = np.where(cruise, v - v1, (lo - v1) + x2)
    return vc, dv1, dv2


def build_segments(s, v0, v1, vc, a, J, dv1=None, dv2=None):
    """Segment durations (N,7), jerks (N,7) and start states (N,8,3) of v0 → vc → v1 over s.

    ``dv1 = vc - v0`` and ``dv2 = vc - v1`` (signed) may be passed when known exactly.
    """
    dv1 = vc - v0 if dv1 is None else dv1
    dv2 = vc - v1 if dv2 is None else dv2
    tj1, tc1, T1, full1 = phase(dv1, a, J)
    tj2, tc2, T2, full2 = phase(dv2, a, J)
    D = 0.5 * (v0 + vc) * T1 + 0.5 * (vc + v1) * T2
    with np.errstate(divide="ignore", invalid="ignore"):
        tv = np.where(vc > 0, np.maximum((s - D) / vc, 0.0), 0.0)
    sg1 = np.where(dv1 >= 0, 1.0, -1.0) * J
    sg2 = np.where(dv2 <= 0, 1.0, -1.0) * J
    zero = np.zeros_like(s)
    durations = np.stack([tj1, tc1, tj1, tv, tj2, tc2, tj2], axis=1)
    jerks = np.stack([sg1, zero, -sg1, zero, sg2, zero, -sg2], axis=1)
    starts = np.empty(s.shape + (8, 3))
    p, vel, acc = zero.copy(), v0.copy(), zero.copy()
    for k in range(7):
        starts[:, k] = np.stack([p, vel, acc], axis=1)
        T, j = durations[:, k], jerks[:, k]
        p = p + T * (vel + T * (acc / 2.0 + T * j / 6.0))
        vel = vel + T * (acc + T * j / 2.0)
        acc = acc + T * j
    # the tail holds the end state: (distance, v1, 0) to rounding, by construction
    starts[:, 7] = np.stack([p, v1, zero], axis=1)
    return durations, jerks, starts, full1 | full2


def profile_label(index: int | None, n: int) -> str:
    """``"profile i: "`` to prefix messages about one row of a batch (empty for one profile)."""
    return "" if index is None or n == 1 else f"profile {index}: "


def total_time(vc, s, v0, v1, a, J):
    D, T1, T2 = change_distance(vc, v0, v1, a, J)
    with np.errstate(divide="ignore", invalid="ignore"):
        cruise = np.where(s - D > 0, (s - D) / vc, 0.0)
    return T1 + T2 + cruise, D


def bisect(f, lo, hi, iterations=110, keep="mid", lo_nonnegative=False):
    """Vectorised bisection of f, whose sign differs between lo and hi.

    ``keep="mid"`` returns the midpoint of the final bracket; ``keep="nonpositive"`` returns
    the end where f <= 0 (to stay on the feasible side of a constraint).
    ``lo_nonnegative`` says f(lo) >= 0 > f(hi) is known, which also handles f(lo) == 0.
    """
    f_lo = np.ones(np.shape(lo), bool) if lo_nonnegative else f(lo) > 0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        pos = fm >= 0 if lo_nonnegative else fm > 0
        same = pos == f_lo
        lo = np.where(same, mid, lo)
        hi = np.where(same, hi, mid)
    if keep == "nonpositive":
        return np.where(f_lo, hi, lo)
    return 0.5 * (lo + hi)


_STRETCH_GRID = 65


def stretch_peak(s, v0, v1, vc_opt, a, J, target, index, n):
    """Cruise speed in (0, vc_opt] giving each move the target duration (vectorised).

    Below the optimum, D(vc) need not be monotone (with v0 < vc < v1 the move speeds up in two
    steps), so the feasible interval ``[vlo, vc_opt]`` where ``D(vc) <= s`` is found on a grid
    of vc, refined by bisection, and the target time is bracketed on the same grid.
    """
    m = s.shape[0]
    frac = np.linspace(0.0, 1.0, _STRETCH_GRID)
    grid = vc_opt[:, None] * frac[None, :]
    col = lambda x: x[:, None]
    Dg, _, _ = change_distance(grid, col(v0), col(v1), col(a), col(J))
    feasible = Dg <= col(s)
    feasible[:, -1] = True
    rows = np.arange(m)
    infeasible_any = ~np.all(feasible, axis=1)
    last_bad = np.where(infeasible_any, _STRETCH_GRID - 1 - np.argmax(~feasible[:, ::-1], axis=1), -1)
    vlo = np.zeros(m)
    if np.any(infeasible_any):
        k = last_bad[infeasible_any]
        r = rows[infeasible_any]
        lo, hi = grid[r, k], grid[r, k + 1]
        sub = (s[r], v0[r], v1[r], a[r], J[r])
        vlo[r] = bisect(lambda x: change_distance(x, *sub[1:3], *sub[3:])[0] - sub[0], lo, hi,
                         keep="nonpositive")
    with np.errstate(divide="ignore", invalid="ignore"):
        Tg, _ = total_time(grid, col(s), col(v0), col(v1), col(a), col(J))
        T_lo, D_lo = total_time(vlo, s, v0, v1, a, J)
    Tg[:, 0] = np.where(Dg[:, 0] < s, np.inf, Tg[:, 0])
    T_lo = np.where((vlo == 0) & (D_lo < s), np.inf, T_lo)
    usable = np.arange(_STRETCH_GRID)[None, :] > last_bad[:, None]
    reach = usable & (Tg >= col(target))
    has = np.any(reach, axis=1)
    k = np.where(has, _STRETCH_GRID - 1 - np.argmax(reach[:, ::-1], axis=1), 0)
    t_max = np.maximum(np.max(np.where(usable, Tg, -np.inf), axis=1), T_lo)
    too_long = ~has & (T_lo < target * (1.0 - 1e-12))
    if np.any(too_long):
        q = int(np.argmax(too_long))
        raise ScurveInfeasibleError(
            f"{profile_label(int(index[q]), n)}cannot stretch to {target[q]:.9g} s: with v0 = {v0[q]:.6g} "
            f"and v1 = {v1[q]:.6g} m/s this move lasts at most {t_max[q]:.9g} s without stopping "
            f"(too long by {target[q] - t_max[q]:.3g} s); lower v0/v1 or split the move",
            "duration", target[q], t_max[q], int(index[q]))
    lo = np.where(has, grid[rows, k], vlo)
    hi = np.where(has, grid[rows, np.minimum(k + 1, _STRETCH_GRID - 1)], grid[rows, np.maximum(last_bad + 1, 0)])
    hi = np.where(has & (k == _STRETCH_GRID - 1), vc_opt, hi)
    with np.errstate(divide="ignore", invalid="ignore"):
        return bisect(lambda x: total_time(x, s, v0, v1, a, J)[0] - target, lo, hi,
                       lo_nonnegative=True)
