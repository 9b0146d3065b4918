"""Seven-segment jerk-limited ("S-curve") motion profiles: Section 3 of the seed paper made exact.

A profile moves a scalar coordinate (path length along a curve, one joint, a rotation angle)
by ``distance`` under ``|v| <= v_max``, ``|a| <= a_max``, ``|j| <= j_max``, starting at speed
``v0`` and ending at ``v1`` with zero acceleration at both ends. Its velocity rises (or falls)
monotonically from v0 to a peak ``vc``, cruises there, and changes monotonically to v1; each
speed change is a symmetric jerk pulse of three segments (``+J, 0, -J`` or ``-J, 0, +J``),
which gives the paper's seven segments: ``[tj1, tc1, tj1, tv, tj2, tc2, tj2]``.

The piecewise polynomials are derived from the jerk directly (docs/robot.md erratum 1: the paper's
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
the distance the two speed changes need, monotone in vc) by safeguarded Newton in
``x = sqrt(vc - max(v0, v1))``, where D is smooth (in vc its slope is infinite at x = 0); a request whose
boundary speeds exceed v_max, or whose distance is shorter than the bare speed change from v0 to
v1, raises :class:`~controller.errors.ScurveInfeasibleError` saying which bound and by how much.

Everything is vectorised: :func:`plan_scurve_batch` plans N profiles in one numpy pass and
:func:`plan_scurve` is the one-profile view of it. Units: whatever the caller's coordinate is,
consistently (m, m/s, m/s², m/s³ for a path; rad, rad/s, ... for a joint); times in s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller.errors import ScurveInfeasibleError
from controller.motion.rows import row_count
from controller.motion.scurve_math import (build_segments, change_distance, general_peak, phase,
                                           profile_label, rest_peak, stretch_peak)
from controller.motion.scurve_scalar import plan_one

REGIMES = ("v_and_a", "v_only", "a_only", "neither")
"""Names of the four regimes, indexed by :attr:`ScurveBatch.regime_index`."""

_REL = 1e-12          # relative slack when comparing boundary speeds to v_max
_DIST_REL = 1e-9      # distances short of the bare speed change by less than this (relative) are
                      # rounding in the caller's reachable-speed arithmetic (the need grows like
                      # sqrt(|v1 - v0|)): accepted, and the profile overshoots by at most that


def _as_batch(name: str, value, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape[0] not in (1, n)):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got {arr.shape}")
    arr = np.broadcast_to(arr, (n,)).astype(float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {float(arr[~np.isfinite(arr)][0])!r}")
    return arr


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

    def sample_rows(self, rows: np.ndarray, t: np.ndarray):
        """Each query in its own profile: ``rows`` (M,) profile indices, ``t`` (M,) times [s].

        For a chain of profiles sampled on one clock (a blended path: query k at local time
        ``t[k]`` of profile ``rows[k]``) in one pass instead of a loop over profiles.

        Returns
        -------
        s, v, a, j : ndarray, each (M,), signed like each profile's distance
        """
        rows = np.asarray(rows)
        t = np.asarray(t, dtype=float)
        if rows.shape != t.shape or rows.ndim != 1:
            raise ValueError(f"rows and t must both have shape (M,), got {rows.shape} and {t.shape}")
        if rows.size and (rows.min() < 0 or rows.max() >= len(self)):
            raise ValueError(f"rows must index the {len(self)} profiles, got {rows.min()}..{rows.max()}")
        tb = self.times[rows]
        idx = row_count(t[:, None] >= tb[:, 1:])
        jerks = np.concatenate([self.jerks, np.zeros((len(self), 1))], axis=1)
        return self._evaluate(t, tb[np.arange(t.size), idx], self.starts[rows, idx],
                              jerks[rows, idx], self.direction[rows])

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
            raise ValueError(f"{profile_label(i, n)}cannot stretch to {target[i]:.9g} s: the "
                             f"time-optimal duration is {current[i]:.9g} s; ask for at least that")
        sign = self.direction
        s = np.abs(self.distance)
        v0, v1 = self.v0 * sign, self.v1 * sign
        a, J = self.a_max, self.j_max
        vc_opt = self.peak_velocity
        need = target > current * (1.0 + 1e-15)
        vc = vc_opt.copy()
        if np.any(need):
            vc[need] = stretch_peak(s[need], v0[need], v1[need], vc_opt[need], a[need], J[need],
                                     target[need], np.nonzero(need)[0], n)
        durations, jerks, starts, a_reached = build_segments(s, v0, v1, vc, a, J)
        return ScurveBatch(self.distance, self.v0, self.v1, self.v_max, a, J, vc, durations,
                           jerks, starts, a_reached)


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


def speed_change_distance(v0, v1, a_max, j_max) -> np.ndarray:
    """Distance [m] a monotone jerk-limited speed change v0 → v1 needs (zero end accelerations).

    The shortest distance over which a profile can start at v0 and end at v1 (the feasibility
    bound of :func:`plan_scurve`). Arrays broadcast; speeds >= 0 [m/s], limits > 0.
    """
    v0, v1 = np.asarray(v0, dtype=float), np.asarray(v1, dtype=float)
    _, _, T, _ = phase(v1 - v0, np.asarray(a_max, dtype=float), np.asarray(j_max, dtype=float))
    return 0.5 * (v0 + v1) * T


def reachable_speed(v0, distance, a_max, j_max, cap=np.inf) -> np.ndarray:
    """The highest speed [m/s] reachable from v0 within ``distance`` [m], at most ``cap``.

    Closed form (vectorised): where a_max is reached, ``(v²-v0²)/(2a) + (v0+v)a/(2J) = d`` is a
    quadratic in v; otherwise ``y = sqrt(v - v0)`` solves the cubic ``y³ + 2 v0 y = d sqrt(J)``
    (hyperbolic form, no cancellation). By symmetry it is also the highest speed from which a
    stop-to-v0 fits in ``distance`` (the backward pass of a blended chain). The result always
    satisfies ``speed_change_distance(v0, v) <= distance`` to rounding, so
    ``plan_scurve(distance, ..., v0, v)`` is feasible.
    """
    v0 = np.asarray(v0, dtype=float)
    d = np.maximum(np.asarray(distance, dtype=float), 0.0)
    a = np.asarray(a_max, dtype=float)
    J = np.asarray(j_max, dtype=float)
    v0, d, a, J, cap = np.broadcast_arrays(v0, d, a, J, np.asarray(cap, dtype=float))
    # not reaching a: y³ + p y = q with p = 2 v0 >= 0, q = d sqrt(J)
    p, q = 2.0 * v0, d * np.sqrt(J)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.sqrt(p / 3.0)
        y_h = 2.0 * r * np.sinh(np.arcsinh(q / (2.0 * r ** 3)) / 3.0)
    y = np.where(p > 0, y_h, np.cbrt(q))
    v_partial = v0 + y * y
    # reaching a: v² + v a²/J + (v0 a²/J - v0² - 2 a d) = 0
    b = a * a / J
    c = v0 * b - v0 * v0 - 2.0 * a * d
    v_full = 0.5 * (-b + np.sqrt(np.maximum(b * b - 4.0 * c, 0.0)))
    v = np.where(v_partial - v0 >= b, v_full, v_partial)
    v = np.maximum(v, v0)
    # never promise more than the distance holds (rounding of the closed forms)
    for _ in range(16):                  # one ulp at a time (D grows like sqrt(v - v0))
        over = speed_change_distance(v0, v, a, J) > d
        if not np.any(over):
            break
        v = np.where(over, np.maximum(np.nextafter(v, v0), v0), v)
    return np.minimum(v, cap)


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
            raise ValueError(f"{profile_label(i, n)}{name} must be > 0, got {float(arr[i])!r}")
    vs0, vs1 = _as_batch("v0", v0, n), _as_batch("v1", v1, n)
    sign = np.where(d < 0, -1.0, 1.0)
    s = np.abs(d)
    u0, u1 = vs0 * sign, vs1 * sign
    for name, arr in (("v0", u0), ("v1", u1)):
        if np.any(arr < 0):
            i = int(np.argmax(arr < 0))
            raise ValueError(f"{profile_label(i, n)}{name} = {float(arr[i] * sign[i])!r} m/s points "
                             f"against the motion (distance {float(d[i])!r} m); give it the sign of the distance")
        over = arr > v * (1.0 + _REL)
        if np.any(over):
            i = int(np.argmax(over))
            raise ScurveInfeasibleError(
                f"{profile_label(i, n)}{name} = {arr[i]:.9g} m/s exceeds v_max = {v[i]:.9g} m/s by "
                f"{arr[i] - v[i]:.3g} m/s; lower {name} or raise v_max",
                name, arr[i], v[i], i if n > 1 else None)
    u0, u1 = np.minimum(u0, v), np.minimum(u1, v)
    rest = (u0 == 0) & (u1 == 0)
    vc = np.empty(n)
    if np.any(rest):
        vc[rest], _ = rest_peak(s[rest], v[rest], a[rest], J[rest])
    dv1, dv2 = vc.copy(), vc.copy()
    moving = ~rest
    if np.any(moving):
        m = np.nonzero(moving)[0]
        need, _, _ = change_distance(np.maximum(u0[m], u1[m]), u0[m], u1[m], a[m], J[m])
        short = s[m] < need * (1.0 - _DIST_REL) - 1e-15
        if np.any(short):
            k = int(np.argmax(short))
            i = int(m[k])
            raise ScurveInfeasibleError(
                f"{profile_label(i, n)}distance {s[i]:.9g} m is shorter than the {need[k]:.9g} m needed to "
                f"change speed from v0 = {u0[i]:.6g} to v1 = {u1[i]:.6g} m/s under a_max = "
                f"{a[i]:.6g}, j_max = {J[i]:.6g} (short by {need[k] - s[i]:.3g} m); bring v0 and "
                f"v1 closer or lengthen the move", "distance", s[i], need[k], i if n > 1 else None)
        vc[m], dv1[m], dv2[m] = general_peak(s[m], u0[m], u1[m], v[m], a[m], J[m])
    durations, jerks, starts, a_reached = build_segments(s, u0, u1, vc, a, J, dv1, dv2)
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
