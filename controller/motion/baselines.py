"""Baseline rest-to-rest profiles for comparison with the S-curve: quintic polynomial, trapezoid.

Both share the S-curve's interface (``.duration``, ``.sample(t) -> (s, v, a, j)``,
``.stretch(duration)``), so a planner can swap them in:

- :func:`plan_quintic`: the seed paper's "five-order polynomial",
  ``s(t) = d (10 τ³ - 15 τ⁴ + 6 τ⁵)``, ``τ = t / T``, with the shortest T meeting the limits
  (peak v = 15/8 d/T, peak a = 10/√3 d/T², peak jerk = 60 d/T³ at both ends).
- :func:`plan_trapezoid`: bang-coast-bang acceleration (unbounded jerk: the jerk is a Dirac
  impulse at each switch, reported as 0 between them), time-optimal under v_max and a_max.

Units: m, m/s, m/s², m/s³ and s (or any consistent coordinate). Negative distances move back.
"""

from __future__ import annotations

import math

import numpy as np

_QUINTIC_V = 15.0 / 8.0
_QUINTIC_A = 10.0 / math.sqrt(3.0)
_QUINTIC_J = 60.0


def _check_limits(**limits: float) -> None:
    for name, value in limits.items():
        if not (value > 0):          # also rejects NaN
            raise ValueError(f"{name} must be > 0, got {value!r}")


class QuinticProfile:
    """Rest-to-rest quintic polynomial over ``distance`` [m] in ``duration`` [s]."""

    def __init__(self, distance: float, duration: float):
        if not math.isfinite(distance):
            raise ValueError(f"distance must be finite, got {distance!r}")
        if not duration >= 0:
            raise ValueError(f"duration must be >= 0, got {duration!r}")
        if duration == 0 and distance != 0:
            raise ValueError(f"a quintic cannot move {distance!r} m in zero time")
        self.distance = float(distance)
        self.duration = float(duration)

    @property
    def peaks(self) -> tuple[float, float, float]:
        """Peak |v|, |a|, |j| [m/s, m/s², m/s³] of this profile."""
        if self.duration == 0:
            return 0.0, 0.0, 0.0
        d, T = abs(self.distance), self.duration
        return _QUINTIC_V * d / T, _QUINTIC_A * d / T ** 2, _QUINTIC_J * d / T ** 3

    def sample(self, t: np.ndarray):
        """``(s, v, a, j)`` at times t (any shape) [s]; held at rest outside ``[0, duration]``."""
        t = np.asarray(t, dtype=float)
        if self.duration == 0:
            z = np.zeros_like(t)
            return z, z, z, z
        T, d = self.duration, self.distance
        inside = (t >= 0) & (t <= T)
        x = np.clip(t / T, 0.0, 1.0)
        s = d * x ** 3 * (10.0 + x * (-15.0 + 6.0 * x))
        v = np.where(inside, d / T * 30.0 * x * x * (1.0 - x) ** 2, 0.0)
        a = np.where(inside, d / T ** 2 * 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x), 0.0)
        j = np.where(inside, d / T ** 3 * 60.0 * (1.0 - 6.0 * x + 6.0 * x * x), 0.0)
        return s, v, a, j

    def stretch(self, duration: float) -> "QuinticProfile":
        """The same move over a longer ``duration`` [s]."""
        if duration < self.duration * (1.0 - 1e-12):
            raise ValueError(f"cannot shorten a quintic from {self.duration:.9g} s to {duration:.9g} s")
        return QuinticProfile(self.distance, max(duration, self.duration))

    def __repr__(self) -> str:
        return f"QuinticProfile(distance={self.distance:.6g}, duration={self.duration:.6g})"


def plan_quintic(distance: float, v_max: float, a_max: float,
                 j_max: float = math.inf) -> QuinticProfile:
    """The shortest rest-to-rest quintic over ``distance`` [m] within v_max, a_max, j_max."""
    _check_limits(v_max=v_max, a_max=a_max, j_max=j_max)
    d = abs(float(distance))
    T = max(_QUINTIC_V * d / v_max, math.sqrt(_QUINTIC_A * d / a_max),
            (_QUINTIC_J * d / j_max) ** (1.0 / 3.0))
    return QuinticProfile(distance, T)


class TrapezoidProfile:
    """Rest-to-rest trapezoidal velocity: accelerate at a, cruise at ``peak_velocity``, brake."""

    def __init__(self, distance: float, peak_velocity: float, a_max: float):
        _check_limits(a_max=a_max)
        if not math.isfinite(distance):
            raise ValueError(f"distance must be finite, got {distance!r}")
        d = abs(float(distance))
        vp = min(float(peak_velocity), math.sqrt(d * a_max))
        if d > 0 and not vp > 0:
            raise ValueError(f"peak_velocity must be > 0 to move, got {peak_velocity!r}")
        self.distance = float(distance)
        self.a_max = float(a_max)
        self.peak_velocity = vp
        self.t_acc = vp / a_max
        self.t_cruise = d / vp - self.t_acc if d > 0 else 0.0
        self.duration = 2.0 * self.t_acc + self.t_cruise

    def sample(self, t: np.ndarray):
        """``(s, v, a, j)`` at times t (any shape) [s]; j is 0 (impulses at switches not shown)."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        a, vp, ta, tc = self.a_max, self.peak_velocity, self.t_acc, self.t_cruise
        sign = -1.0 if self.distance < 0 else 1.0
        d = abs(self.distance)
        tb = t - ta - tc                       # time into braking
        s = np.where(t < ta, 0.5 * a * t * t,
                     np.where(tb <= 0, 0.5 * a * ta * ta + vp * (t - ta),
                              d - 0.5 * a * (ta - tb) ** 2))
        v = np.where(t < ta, a * t, np.where(tb <= 0, vp, a * (ta - tb)))
        acc = np.where(t < ta, a, np.where(tb <= 0, 0.0, -a))
        acc = np.where((t <= 0) | (t >= self.duration), 0.0, acc)
        return sign * s, sign * v, sign * acc, np.zeros_like(t)

    def stretch(self, duration: float) -> "TrapezoidProfile":
        """The same move over a longer ``duration`` [s] (lower cruise speed, same a_max)."""
        if duration < self.duration * (1.0 - 1e-12):
            raise ValueError(f"cannot shorten a trapezoid from {self.duration:.9g} s to {duration:.9g} s")
        d, a = abs(self.distance), self.a_max
        T = max(duration, self.duration)
        disc = max(a * a * T * T - 4.0 * a * d, 0.0)
        vp = 2.0 * d / (T + math.sqrt(disc) / a) if d > 0 else 0.0   # small root, no cancellation
        return TrapezoidProfile(self.distance, vp if d > 0 else 1.0, a)

    def __repr__(self) -> str:
        return f"TrapezoidProfile(distance={self.distance:.6g}, duration={self.duration:.6g})"


def plan_trapezoid(distance: float, v_max: float, a_max: float) -> TrapezoidProfile:
    """The time-optimal rest-to-rest trapezoid over ``distance`` [m] within v_max and a_max."""
    _check_limits(v_max=v_max, a_max=a_max)
    return TrapezoidProfile(distance, v_max, a_max)
