"""Executing a planned trajectory by time-scaling: override, hold and continue on the same path.

The planner gives joint samples ``q(t)`` on a grid. The executor keeps its own trajectory time
``tau`` and advances it by ``rate * dt`` each period, where ``rate`` follows
``override * (0 if held else 1) * cap`` through a jerk-limited :class:`~controller.runtime.ramp.Ramp`.
The setpoint is always ``q(tau)``: a hold slows down and stops *on* the path, continue speeds up
along the very same samples, and an override change during motion only changes how fast the path
is traversed. Since ``d/dt q(tau) = q'(tau) * rate``, the ramp's bounds are chosen from the
trajectory's own peak joint speeds so that the extra acceleration and jerk the scaling adds stay
within half the robot's limits.
"""

from __future__ import annotations

import numpy as np

from controller.runtime.ramp import Ramp

#: Bounds of the time-scale ramp [1/s, 1/s^2]: a hold from full speed takes 0.1 to 0.6 s.
RATE_RATE = (2.0, 20.0)
RATE_ACCEL = (8.0, 400.0)


def rate_limits(qd: np.ndarray, accel: np.ndarray, jerk: np.ndarray) -> tuple[float, float]:
    """Ramp bounds for a trajectory with joint velocities ``qd`` (N, 6) [rad/s].

    ``accel`` and ``jerk`` are the robot's (6,) limits; half of them is granted to the scaling.
    """
    peak = np.max(np.abs(qd), axis=0) if len(qd) else np.zeros(6)
    peak = np.maximum(peak, 1e-9)
    rate = float(np.min(0.5 * accel / peak))
    acc = float(np.min(0.5 * jerk / peak))
    return (float(np.clip(rate, *RATE_RATE)), float(np.clip(acc, *RATE_ACCEL)))


class TrajectoryExecutor:
    """Walk one trajectory's samples at a smoothly varying speed.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times [s], increasing, starting at 0.
    q : ndarray, shape (N, 6)
        Joint setpoints [rad].
    lines : ndarray of int, shape (N,), optional
        Program line of each sample (0 when unknown).
    rate, accel : bounds of the time-scale ramp (see :func:`rate_limits`).
    cap : largest time-scale allowed (< 1 when, e.g., T1 must slow a trajectory planned faster).
    start : trajectory time to start at [s] (continue after a reset re-enters mid-path).
    initial_rate : time-scale at the start. A trajectory starts at rest, so it may start at full
        rate (the planned timing exactly); entering mid-path needs 0 (ramp up from standstill).
    """

    def __init__(self, t: np.ndarray, q: np.ndarray, lines: np.ndarray | None = None,
                 rate: float = 4.0, accel: float = 40.0, cap: float = 1.0, start: float = 0.0,
                 initial_rate: float = 0.0):
        t = np.asarray(t, dtype=float)
        q = np.asarray(q, dtype=float)
        if t.ndim != 1 or q.shape != (len(t), 6) or len(t) < 1:
            raise ValueError(f"trajectory needs t (N,) and q (N, 6), got {t.shape} and {q.shape}")
        self.t, self.q = t, q
        self.lines = np.zeros(len(t), dtype=int) if lines is None else np.asarray(lines, dtype=int)
        self.duration = float(t[-1])
        self.tau = min(max(float(start), 0.0), self.duration)
        self.cap = float(cap)
        self.ramp = Ramp(rate, accel, min(max(initial_rate, 0.0), self.cap))
        self._i = int(np.searchsorted(t, self.tau, side="right")) - 1

    @property
    def rate(self) -> float:
        """Present time-scale (trajectory seconds per controller second)."""
        return self.ramp.x

    @property
    def done(self) -> bool:
        return self.tau >= self.duration

    @property
    def stopped(self) -> bool:
        """At rest on the path (held, or not started)."""
        return self.ramp.x == 0.0 and self.ramp.xd == 0.0

    @property
    def line(self) -> int:
        return int(self.lines[max(self._i, 0)])

    def setpoint(self) -> np.ndarray:
        """``q(tau)`` by linear interpolation between the two samples around ``tau``."""
        t, i = self.t, self._i
        if i >= len(t) - 1:
            return self.q[-1].copy()
        i = max(i, 0)
        h = (self.tau - t[i]) / (t[i + 1] - t[i])
        return self.q[i] + h * (self.q[i + 1] - self.q[i])

    def step(self, dt: float, target_rate: float) -> np.ndarray:
        """Advance one period ``dt`` [s] toward ``target_rate`` (0 = hold); returns the setpoint."""
        before = self.ramp.x
        rate = self.ramp.step(min(max(target_rate, 0.0), self.cap), dt)
        if (rate > 0.0 or before > 0.0) and not self.done:
            self.tau = min(self.tau + 0.5 * (before + rate) * dt, self.duration)
            t = self.t
            while self._i < len(t) - 1 and t[self._i + 1] <= self.tau:
                self._i += 1
        return self.setpoint()
