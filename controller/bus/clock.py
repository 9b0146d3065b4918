"""The master's two clocks: lockstep (simulated time) and realtime (wall-clock deadlines).

Both count cycles ``k`` and give bus time ``t = k * period``; the realtime clock additionally
waits for each deadline ``t0 + k * period`` (anchored at the start, so no drift accumulates),
records the start jitter and counts late cycles and overruns.
"""

from __future__ import annotations

import time

import numpy as np

SPIN = 0.0003  # [s] the realtime clock sleeps until this close to a deadline, then spins


class LockstepClock:
    """Simulated time: a cycle starts as soon as the previous one is done."""

    realtime = False

    def __init__(self, period: float, start: float = 0.0):
        self.period = period
        self.start = start
        self.k = 0

    @property
    def time(self) -> float:
        """Bus time of the current cycle's start [s]."""
        return self.start + self.k * self.period

    def wait(self) -> tuple[float, bool]:
        """(jitter [s], late) of the cycle about to start: always (0, False)."""
        return 0.0, False

    def advance(self) -> None:
        self.k += 1

    def rebase(self, start: float) -> None:
        """Continue the cycle grid from bus time ``start`` (after boot and configuration)."""
        self.start = start
        self.k = 0


class RealtimeClock:
    """Wall-clock deadlines ``t0 + k * period`` with jitter statistics.

    Parameters
    ----------
    period : float
        [s]
    late_tolerance : float
        A cycle starting more than this after its deadline is late [s].
    """

    realtime = True

    def __init__(self, period: float, late_tolerance: float = 0.001):
        self.period = period
        self.late_tolerance = late_tolerance
        self.t0: float | None = None
        self.k = 0
        self.start = 0.0
        self.late_cycles = 0
        self.overruns = 0
        self._jitter: list[float] = []

    @property
    def time(self) -> float:
        return self.start + self.k * self.period

    def rebase(self, start: float) -> None:
        self.start = start
        self.t0 = None
        self.k = 0

    def wait(self) -> tuple[float, bool]:
        """Sleep until this cycle's deadline; return (jitter [s], late)."""
        now = time.perf_counter()
        if self.t0 is None:
            self.t0 = now
        deadline = self.t0 + self.k * self.period
        if now > deadline + self.period:  # fell behind a whole period: skip, stay on the grid
            skipped = int((now - deadline) // self.period)
            self.overruns += skipped
            self.k += skipped
            deadline += skipped * self.period
        remaining = deadline - now
        if remaining > SPIN:
            time.sleep(remaining - SPIN)
        while time.perf_counter() < deadline:
            pass
        jitter = time.perf_counter() - deadline
        self._jitter.append(jitter)
        late = jitter > self.late_tolerance
        if late:
            self.late_cycles += 1
        return jitter, late

    def advance(self) -> None:
        self.k += 1

    def deadline_remaining(self) -> float:
        """Seconds left until the next cycle's deadline."""
        if self.t0 is None:
            return self.period
        return self.t0 + (self.k + 1) * self.period - time.perf_counter()

    def jitter_stats(self) -> tuple[float, float, float, float]:
        """(p50, p99, max [s], share of cycles on time)."""
        if not self._jitter:
            return 0.0, 0.0, 0.0, 1.0
        j = np.asarray(self._jitter)
        on_time = float(np.mean(j <= self.late_tolerance))
        return float(np.percentile(j, 50)), float(np.percentile(j, 99)), float(j.max()), on_time
