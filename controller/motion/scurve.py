"""Seven-segment jerk-limited ("S-curve") motion profiles: Section 3 of the seed paper made exact.

A profile moves a scalar coordinate (path length along a curve, one joint, a rotation angle)
by ``distance`` under ``|v| <= v_max``, ``|a| <= a_max``, ``|j| <= j_max``, starting at speed
``v0`` and ending at ``v1`` with zero acceleration at both ends. Its velocity rises (or falls)
monotonically from v0 to a peak ``vc``, cruises there, and changes monotonically to v1; each
speed change is a symmetric jerk pulse of three segments (``+J, 0, -J`` or ``-J, 0, +J``),
which gives the paper's seven segments: ``[tj1, tc1, tj1, tv, tj2, tc2, tj2]``.

The piecewise polynomials are derived from the jerk directly (ROBOT.md erratum 1: the paper's
Formulas 50/51 mix segment durations and end times), and the rest-to-rest case uses the
corrected case conditions. With ``s1 = v²/(2a) + v a/(2J)`` and ``s2 = a³/J²``:

==============  ==========================================  ====================================
regime          condition                                    peak speed ``vc``
==============  ==========================================  ====================================
``v_and_a``     ``v >= a²/J`` and ``s >= 2 s1``              ``v_max``
``v_only``      ``v < a²/J`` and ``s >= 2 v sqrt(v/J)``      ``v_max``
``a_only``      ``v >= a²/J`` and ``2 s2 <= s < 2 s1``       ``a/2 (sqrt(a²/J² + 4s/a) - a/J)``
``neither``     ``s < 2 s2``, or ``v < a²/J`` and            ``(s² J / 4)^(1/3)``
                ``s < 2 v sqrt(v/J)``
==============  ==========================================  ====================================

These rest-to-rest profiles are time-optimal (checked against Ruckig in the tests). With
``v0, v1 != 0`` the peak speed solves ``D(vc) = distance`` on ``[max(v0, v1), v_max]`` (``D`` is
the distance the two speed changes need, monotone in vc) by safeguarded Newton; a request whose
boundary speeds exceed v_max, or whose distance is shorter than the bare speed change from v0 to
v1, raises :class:`~controller.errors.ScurveInfeasibleError` saying which bound and by how much.

Everything is vectorised: :func:`plan_scurve_batch` plans N profiles in one numpy pass and
:func:`plan_scurve` is the one-profile view of it. Units: whatever the caller's coordinate is,
consistently (m, m/s, m/s², m/s³ for a path; rad... for a joint); times in s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller.errors import ScurveInfeasibleError
from controller.motion.scurve_scalar import plan_one

REGIMES = ("v_and_a", "v_only", "a_only", "neither")
"""Names of the four regimes, indexed by :attr:`ScurveBatch.regime_index`."""

_REL = 1e-12          # relative slack when comparing boundary speeds to v_max
_DIST_REL = 1e-9      # distances short of the bare speed change by less than this (relative) are
                      # rounding in the caller's reachable-speed arithmetic (the need grows like
                      # sqrt(|v1 - v0|)): accepted, and the profile overshoots by at most that
_NEWTON_MAX_ITER = 100


# --- the math on arrays -------------------------------------------------------------------


def _phase(dv: np.ndarray, a: np.ndarray, J: np.ndarray):
    """A monotone speed change by ``|dv|`` with zero end accelerations.

    Returns ``(tj, tc, T, full)``: jerk-pulse duration, constant-acceleration duration, total
    duration ``2 tj + tc`` [s] and whether ``a`` is reached (``|dv| >= a²/J``).
    """
    dv = np.abs(dv)
    full = dv >= a * a / J
    tj = np.where(full, a / J, np.sqrt(dv / J))
    tc = np.where(full, np.maximum(dv / a - a / J, 0.0), 0.0)
    return tj, tc, 2.0 * tj + tc, full


def _change_distance(vc, v0, v1, a, J, dv1=None, dv2=None):
    """Distance [m] of the two speed changes v0 → vc → v1 (a symmetric pulse covers (vs+ve)/2 T).

    ``dv1 = vc - v0`` and ``dv2 = vc - v1`` may be given when known more precisely than the
    differences (near ``vc = v0`` the distance grows like sqrt(dv), so one rounding of vc
    would cost ~1e-8 of the distance).
    """
    _, _, T1, _ = _phase(vc - v0 if dv1 is None else dv1, a, J)
    _, _, T2, _ = _phase(vc - v1 if dv2 is None else dv2, a, J)
    return 0.5 * (v0 + vc) * T1 + 0.5 * (vc + v1) * T2, T1, T2


def _rest_peak(s, v, a, J):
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


def _distance_in_x(x, lo, v0, v1, a, J):
    """``D`` and ``dD/dx`` with ``vc = lo + x²``, ``lo = max(v0, v1)``: smooth at x = 0."""
    x2 = x * x
    vc = lo + x2
    c0, c1 = lo - v0, lo - v1           # >= 0, and one of them is exactly 0
    D, T1, T2 = _change_distance(vc, v0, v1, a, J, c0 + x2, c1 + x2)
    slope = 0.5 * (T1 + T2) * 2.0 * x
    for c, vb in ((c0, v0), (c1, v1)):
        dv = c + x2
        full = dv >= a * a / J
        with np.errstate(divide="ignore", invalid="ignore"):
            partial = np.where(dv > 0, 2.0 * x / np.sqrt(J * dv), 2.0 / np.sqrt(J))
        slope = slope + 0.5 * (vc + vb) * np.where(full, 2.0 * x / a, partial)
    return D, slope


def _general_peak(s, v0, v1, v, a, J):
    """Peak speed solving ``D(vc) = s`` on [max(v0, v1), v_max], as ``(vc, vc - v0, vc - v1)``.

    Solved for ``x = sqrt(vc - max(v0, v1))`` by safeguarded Newton (vectorised): D is smooth in
    x where it has an infinite slope in vc, so the root is found to rounding in D, not in vc.
    """
    lo = np.maximum(v0, v1)
    x_hi = np.sqrt(v - lo)
    D_hi, _, _ = _change_distance(v, v0, v1, a, J)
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
            D, slope = _distance_in_x(xa, lo_c[act], v0_[act], v1_[act], a_[act], J_[act])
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
            D, _ = _distance_in_x(xx, lo_c, v0_, v1_, a_, J_)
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


def _build(s, v0, v1, vc, a, J, dv1=None, dv2=None):
    """Segment durations (N,7), jerks (N,7) and start states (N,8,3) of v0 → vc → v1 over s.

    ``dv1 = vc - v0`` and ``dv2 = vc - v1`` (signed) may be passed when known exactly.
    """
    dv1 = vc - v0 if dv1 is None else dv1
    dv2 = vc - v1 if dv2 is None else dv2
    tj1, tc1, T1, full1 = _phase(dv1, a, J)
    tj2, tc2, T2, full2 = _phase(dv2, a, J)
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


def _as_batch(name: str, value, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape[0] not in (1, n)):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got {arr.shape}")
    arr = np.broadcast_to(arr, (n,)).astype(float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {float(arr[~np.isfinite(arr)][0])!r}")
    return arr


def _at(index: int | None, n: int) -> str:
    return "" if index is None or n == 1 else f"profile {index}: "


# --- the profiles -------------------------------------------------------------------------


@dataclass(frozen=True)
class ScurveBatch:
    """N seven-segment profiles planned together. Build with :func:`plan_scurve_batch`.

    Attributes (all (N,) unless said)
    ----------
    distance : signed distance [m]; ``v0``, ``v1`` signed boundary velocities [m/s]
    v_max, a_max, j_max : the limits used [m/s, m/s², m/s³]
    peak_velocity : cruise speed ``vc`` >= 0 along the direction of motion [m/s]
    durations : (N, 7) segment durations [s]; ``jerks`` (N, 7) signed per segment [m/s³]
    starts : (N, 8, 3) ``(s, v, a)`` at the start of each segment and at the end (row 7),
        along the direction of motion
    """

    distance: np.ndarray
    v0: np.ndarray
    v1: np.ndarray
    v_max: np.ndarray
    a_max: np.ndarray
    j_max: np.ndarray
    peak_velocity: np.ndarray
    durations: np.ndarray
    jerks: np.ndarray
    starts: np.ndarray
    a_reached: np.ndarray

    def __len__(self) -> int:
        return self.distance.shape[0]

    def __getitem__(self, i: int) -> "ScurveProfile":
        i = int(i)
        fields = {k: getattr(self, k)[i:i + 1] for k in self.__dataclass_fields__}
        return ScurveProfile(ScurveBatch(**fields))

    @property
    def duration(self) -> np.ndarray:
        """Total durations (N,) [s]."""
        return self.durations.sum(axis=1)

    @property
    def times(self) -> np.ndarray:
        """Segment boundaries (N, 8) [s]: 0, end of segment 1, ..., duration."""
        out = np.zeros((len(self), 8))
        np.cumsum(self.durations, axis=1, out=out[:, 1:])
        return out

    @property
    def direction(self) -> np.ndarray:
        """+1 or -1 (N,): the sign of the distance (+1 for zero)."""
        return np.where(self.distance < 0, -1.0, 1.0)

    @property
    def regime_index(self) -> np.ndarray:
        """Regime per profile (N,) as an index into :data:`REGIMES`."""
        v_reached = self.peak_velocity >= self.v_max * (1.0 - 1e-12)
        return np.select([v_reached & self.a_reached, v_reached, self.a_reached], [0, 1, 2], 3)

    def sample(self, t: np.ndarray):
        """Position, velocity, acceleration and jerk at times t.

        Parameters
        ----------
        t : array_like, shape (M,) (the same times for every profile) or (N, M) [s]
            Times outside ``[0, duration]`` extrapolate at constant v0 (before) or v1 (after).

        Returns
        -------
        s, v, a, j : ndarray, each (N, M) [m, m/s, m/s², m/s³], signed like ``distance``
        """
        t = np.asarray(t, dtype=float)
        n = len(self)
        if t.ndim == 1:
            t = np.broadcast_to(t, (n, t.shape[0]))
        elif t.ndim != 2 or t.shape[0] != n:
            raise ValueError(f"t must have shape (M,) or ({n}, M), got {t.shape}")
        tb = self.times
        idx = (t[:, :, None] >= tb[:, None, 1:]).sum(axis=2)          # 0..7, 7 = after the end
        rows = np.arange(n)[:, None]
        return self._evaluate(t, tb[rows, idx], self.starts[rows, idx],
                              np.concatenate([self.jerks, np.zeros((n, 1))], axis=1)[rows, idx],
                              self.direction[:, None])

    @staticmethod
    def _evaluate(t, t_start, state, jerk, sign):
        before = t < 0
        tau = np.where(before, t, t - t_start)
        jerk = np.where(before, 0.0, jerk)
        s0, v0, a0 = state[..., 0], state[..., 1], state[..., 2]
        a0 = np.where(before, 0.0, a0)
        s0 = np.where(before, 0.0, s0)
        s = s0 + tau * (v0 + tau * (a0 / 2.0 + tau * jerk / 6.0))
        v = v0 + tau * (a0 + tau * jerk / 2.0)
        a = a0 + tau * jerk
        return sign * s, sign * v, sign * a, sign * jerk

    def stretch(self, duration) -> "ScurveBatch":
        """The same moves (distance, v0, v1, limits) taking the given longer durations.

        The cruise speed is lowered until the duration matches (the shape stays jerk-limited
        with zero end accelerations), e.g. to synchronise axes or path and orientation.

        Parameters
        ----------
        duration : float or (N,) [s], each >= the profile's time-optimal duration

        Raises
        ------
        ValueError
            if a duration is shorter than the time-optimal one.
        ScurveInfeasibleError
            (``bound="duration"``) if non-zero boundary speeds make the move unable to last
            that long without stopping or reversing.
        """
        n = len(self)
        target = _as_batch("duration", duration, n)
        current = self.duration
        short = target < current * (1.0 - 1e-12)
        if np.any(short):
            i = int(np.argmax(short))
            raise ValueError(f"{_at(i, n)}cannot stretch to {target[i]:.9g} s: the time-optimal "
                             f"duration is {current[i]:.9g} s; ask for at least that")
        sign = self.direction
        s = np.abs(self.distance)
        v0, v1 = self.v0 * sign, self.v1 * sign
        a, J = self.a_max, self.j_max
        vc_opt = self.peak_velocity
        need = target > current * (1.0 + 1e-15)
        vc = vc_opt.copy()
        if np.any(need):
            vc[need] = _stretch_peak(s[need], v0[need], v1[need], vc_opt[need], a[need], J[need],
                                     target[need], np.nonzero(need)[0], n)
        durations, jerks, starts, a_reached = _build(s, v0, v1, vc, a, J)
        return ScurveBatch(self.distance, self.v0, self.v1, self.v_max, a, J, vc, durations,
                           jerks, starts, a_reached)


def _total_time(vc, s, v0, v1, a, J):
    D, T1, T2 = _change_distance(vc, v0, v1, a, J)
    with np.errstate(divide="ignore", invalid="ignore"):
        cruise = np.where(s - D > 0, (s - D) / vc, 0.0)
    return T1 + T2 + cruise, D


def _bisect(f, lo, hi, iterations=110, keep="mid", lo_nonnegative=False):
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


def _stretch_peak(s, v0, v1, vc_opt, a, J, target, index, n):
    """Cruise speed in (0, vc_opt] giving each move the target duration (vectorised).

    Below the optimum, D(vc) need not be monotone (with v0 < vc < v1 the move speeds up in two
    steps), so the feasible interval ``[vlo, vc_opt]`` where ``D(vc) <= s`` is found on a grid
    of vc, refined by bisection, and the target time is bracketed on the same grid.
    """
    m = s.shape[0]
    frac = np.linspace(0.0, 1.0, _STRETCH_GRID)
    grid = vc_opt[:, None] * frac[None, :]
    col = lambda x: x[:, None]
    Dg, _, _ = _change_distance(grid, col(v0), col(v1), col(a), col(J))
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
        vlo[r] = _bisect(lambda x: _change_distance(x, *sub[1:3], *sub[3:])[0] - sub[0], lo, hi,
                         keep="nonpositive")
    with np.errstate(divide="ignore", invalid="ignore"):
        Tg, _ = _total_time(grid, col(s), col(v0), col(v1), col(a), col(J))
        T_lo, D_lo = _total_time(vlo, s, v0, v1, a, J)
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
            f"{_at(int(index[q]), n)}cannot stretch to {target[q]:.9g} s: with v0 = {v0[q]:.6g} "
            f"and v1 = {v1[q]:.6g} m/s this move lasts at most {t_max[q]:.9g} s without stopping "
            f"(too long by {target[q] - t_max[q]:.3g} s); lower v0/v1 or split the move",
            "duration", target[q], t_max[q], int(index[q]))
    lo = np.where(has, grid[rows, k], vlo)
    hi = np.where(has, grid[rows, np.minimum(k + 1, _STRETCH_GRID - 1)], grid[rows, np.maximum(last_bad + 1, 0)])
    hi = np.where(has & (k == _STRETCH_GRID - 1), vc_opt, hi)
    with np.errstate(divide="ignore", invalid="ignore"):
        return _bisect(lambda x: _total_time(x, s, v0, v1, a, J)[0] - target, lo, hi,
                       lo_nonnegative=True)


class ScurveProfile:
    """One seven-segment profile: the one-row view of a :class:`ScurveBatch`.

    Attributes mirror the batch as floats: ``distance``, ``v0``, ``v1``, ``v_max``, ``a_max``,
    ``j_max``, ``peak_velocity``, ``duration`` [s], ``durations`` (7,), ``times`` (8,),
    ``regime`` (one of :data:`REGIMES`).
    """

    def __init__(self, batch: ScurveBatch):
        if len(batch) != 1:
            raise ValueError(f"a ScurveProfile holds one profile, got a batch of {len(batch)}")
        self.batch = batch
        for name in ("distance", "v0", "v1", "v_max", "a_max", "j_max", "peak_velocity"):
            setattr(self, name, float(getattr(batch, name)[0]))
        self.durations = batch.durations[0]
        self.times = batch.times[0]
        self.duration = float(self.times[-1])
        self._jerks = np.append(batch.jerks[0], 0.0)
        self._starts = batch.starts[0]
        self._sign = float(batch.direction[0])

    @property
    def regime(self) -> str:
        return REGIMES[int(self.batch.regime_index[0])]

    def sample(self, t: np.ndarray):
        """Position, velocity, acceleration and jerk at times t.

        Parameters
        ----------
        t : array_like, shape (M,) or scalar [s]; outside ``[0, duration]`` the motion
            continues at constant v0 (before) or v1 (after).

        Returns
        -------
        s, v, a, j : ndarray, each shaped like t [m, m/s, m/s², m/s³]
        """
        t = np.asarray(t, dtype=float)
        idx = np.searchsorted(self.times[1:], t, side="right")
        return ScurveBatch._evaluate(t, self.times[idx], self._starts[idx], self._jerks[idx],
                                     self._sign)

    def stretch(self, duration: float) -> "ScurveProfile":
        """This move taking ``duration`` [s] (>= :attr:`duration`); see :meth:`ScurveBatch.stretch`."""
        return ScurveProfile(self.batch.stretch(duration))

    def __repr__(self) -> str:
        return (f"ScurveProfile(distance={self.distance:.6g}, v0={self.v0:.6g}, v1={self.v1:.6g}, "
                f"duration={self.duration:.6g}, regime={self.regime!r})")


# --- planning -----------------------------------------------------------------------------


def plan_scurve_batch(distance, v_max, a_max, j_max, v0=0.0, v1=0.0) -> ScurveBatch:
    """Plan N time-optimal seven-segment profiles at once.

    Parameters
    ----------
    distance : float or (N,) [m]; negative moves backwards (v0, v1 then <= 0).
    v_max, a_max, j_max : float or (N,), > 0 [m/s, m/s², m/s³]
    v0, v1 : float or (N,) [m/s], start and end velocity, signed like distance,
        with ``|v0|, |v1| <= v_max``. Accelerations at both ends are zero.

    Returns
    -------
    ScurveBatch

    Raises
    ------
    ValueError
        for non-finite or non-positive limits, or a boundary velocity against the motion.
    ScurveInfeasibleError
        (for the first offending profile) if ``|v0|`` or ``|v1|`` exceeds v_max, or the
        distance is shorter than the speed change from v0 to v1 needs.
    """
    d = np.atleast_1d(np.asarray(distance, dtype=float))
    if d.ndim != 1:
        raise ValueError(f"distance must be a scalar or have shape (N,), got {d.shape}")
    n = d.shape[0]
    d = _as_batch("distance", d, n)
    v, a, J = (_as_batch(k, x, n) for k, x in (("v_max", v_max), ("a_max", a_max), ("j_max", j_max)))
    for name, arr in (("v_max", v), ("a_max", a), ("j_max", J)):
        if np.any(arr <= 0):
            i = int(np.argmax(arr <= 0))
            raise ValueError(f"{_at(i, n)}{name} must be > 0, got {float(arr[i])!r}")
    vs0, vs1 = _as_batch("v0", v0, n), _as_batch("v1", v1, n)
    sign = np.where(d < 0, -1.0, 1.0)
    s = np.abs(d)
    u0, u1 = vs0 * sign, vs1 * sign
    for name, arr in (("v0", u0), ("v1", u1)):
        if np.any(arr < 0):
            i = int(np.argmax(arr < 0))
            raise ValueError(f"{_at(i, n)}{name} = {float(arr[i] * sign[i])!r} m/s points against the "
                             f"motion (distance {float(d[i])!r} m); give it the sign of the distance")
        over = arr > v * (1.0 + _REL)
        if np.any(over):
            i = int(np.argmax(over))
            raise ScurveInfeasibleError(
                f"{_at(i, n)}{name} = {arr[i]:.9g} m/s exceeds v_max = {v[i]:.9g} m/s by "
                f"{arr[i] - v[i]:.3g} m/s; lower {name} or raise v_max",
                name, arr[i], v[i], i if n > 1 else None)
    u0, u1 = np.minimum(u0, v), np.minimum(u1, v)
    rest = (u0 == 0) & (u1 == 0)
    vc = np.empty(n)
    if np.any(rest):
        vc[rest], _ = _rest_peak(s[rest], v[rest], a[rest], J[rest])
    dv1, dv2 = vc.copy(), vc.copy()
    moving = ~rest
    if np.any(moving):
        m = np.nonzero(moving)[0]
        need, _, _ = _change_distance(np.maximum(u0[m], u1[m]), u0[m], u1[m], a[m], J[m])
        short = s[m] < need * (1.0 - _DIST_REL) - 1e-15
        if np.any(short):
            k = int(np.argmax(short))
            i = int(m[k])
            raise ScurveInfeasibleError(
                f"{_at(i, n)}distance {s[i]:.9g} m is shorter than the {need[k]:.9g} m needed to "
                f"change speed from v0 = {u0[i]:.6g} to v1 = {u1[i]:.6g} m/s under a_max = "
                f"{a[i]:.6g}, j_max = {J[i]:.6g} (short by {need[k] - s[i]:.3g} m); bring v0 and "
                f"v1 closer or lengthen the move", "distance", s[i], need[k], i if n > 1 else None)
        vc[m], dv1[m], dv2[m] = _general_peak(s[m], u0[m], u1[m], v[m], a[m], J[m])
    durations, jerks, starts, a_reached = _build(s, u0, u1, vc, a, J, dv1, dv2)
    return ScurveBatch(d, vs0, vs1, v, a, J, vc, durations, jerks, starts, a_reached)


def plan_scurve(distance: float, v_max: float, a_max: float, j_max: float,
                v0: float = 0.0, v1: float = 0.0) -> ScurveProfile:
    """Plan one time-optimal seven-segment profile (see :func:`plan_scurve_batch`).

    Parameters
    ----------
    distance : float [m] (negative moves backwards)
    v_max, a_max, j_max : float > 0 [m/s, m/s², m/s³]
    v0, v1 : float [m/s], boundary velocities signed like distance, ``|v| <= v_max``

    Returns
    -------
    ScurveProfile with ``.duration`` [s] and ``.sample(t) -> (s, v, a, j)``
    """
    for name, x in (("distance", distance), ("v_max", v_max), ("a_max", a_max),
                    ("j_max", j_max), ("v0", v0), ("v1", v1)):
        if np.ndim(x) != 0:
            raise ValueError(f"plan_scurve takes scalars; {name} has shape {np.shape(x)} "
                             f"(use plan_scurve_batch for arrays)")
    try:
        d, v, a, J, w0, w1 = (float(x) for x in (distance, v_max, a_max, j_max, v0, v1))
    except (TypeError, ValueError):
        return ScurveProfile(plan_scurve_batch(distance, v_max, a_max, j_max, v0, v1))
    sign = -1.0 if d < 0 else 1.0
    fast = plan_one(abs(d), v, a, J, w0 * sign, w1 * sign, _REL, _DIST_REL)
    if fast is None:        # invalid or infeasible: the vectorised path raises the full error
        return ScurveProfile(plan_scurve_batch(distance, v_max, a_max, j_max, v0, v1))
    vc, durations, jerks, starts, a_reached = fast
    one = lambda x: np.array([x], dtype=float)
    return ScurveProfile(ScurveBatch(one(d), one(w0), one(w1), one(v), one(a), one(J), one(vc),
                                     np.array([durations]), np.array([jerks]),
                                     np.array([starts]), np.array([a_reached])))
