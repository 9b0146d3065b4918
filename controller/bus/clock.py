"""The master's two clocks: lockstep (simulated time) and realtime (wall-clock deadlines).

Both count cycles ``k`` and give bus time ``t = k * period``; the realtime clock additionally
waits for each deadline ``t0 + k * period`` (anchored at the start, so no drift accumulates),
records the start jitter and counts late cycles and overruns.
"""

from __future__ import annotations

import os
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Iterator

from controller.bus.jitter import WindowedPercentiles
from controller.fieldbus.network import CYCLIC_PRIORITY  # noqa: F401 (the clock's API)

_sleep = time.sleep
JITTER_HISTORY = 32768   # start jitters kept for the percentiles (over 60 s at 2 ms)

#: [s] work between two waits longer than this is counted (busy or held) in the statistics
LONG_WORK = 0.002
SPIN = 0.00002  # [s] the realtime clock sleeps until this close to a deadline, then spins
#: Start-jitter histogram: bins of this width [s], the last bin holds everything beyond.
HISTOGRAM_BIN = 0.00005
HISTOGRAM_BINS = 400          # 0 .. 20 ms


@contextmanager
def realtime_priority(priority: int = CYCLIC_PRIORITY, enabled: bool = True) -> Iterator[bool]:
    """Run the calling thread under ``SCHED_FIFO`` for the ``with`` block, as a real controller
    runs its interpolation task, and restore its policy afterwards.

    Yields whether the OS granted it (it needs root or CAP_SYS_NICE, and Linux); without it the
    thread runs at normal priority and the realtime clock reports more late cycles on a busy
    machine. The thread sleeps most of each period, so it never starves the others.
    ``enabled=False`` leaves the thread as it is (to measure the difference).
    """
    granted = False
    previous = None
    if enabled and hasattr(os, "sched_setscheduler"):
        try:
            previous = (os.sched_getscheduler(0), os.sched_getparam(0))
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
            granted = True
        except (OSError, ValueError):
            granted = False
    try:
        yield granted
    finally:
        if granted and previous is not None:
            try:
                os.sched_setscheduler(0, previous[0], previous[1])
            except OSError:
                pass


@dataclass(frozen=True)
class ClockStatistics:
    """A clock's counters, the same fields for both clocks (a lockstep clock is never late).

    ``longest_work`` is (wall, CPU of the thread) [s]; ``histogram`` the cumulative start-jitter
    counts in bins of :data:`HISTOGRAM_BIN`."""

    realtime: bool = False
    late_cycles: int = 0
    overruns: int = 0
    late_after_work: int = 0
    longest_work: tuple[float, float] = (0.0, 0.0)
    long_works_busy: int = 0
    long_works_held: int = 0
    histogram: list[int] = field(default_factory=list)


def _sync_delay(simulation) -> float:
    """This SYNC's extra delay [s] from the simulation's injected SYNC jitter (0 without one)."""
    faults = simulation.faults if simulation is not None else None
    return faults.sync_delay() if faults is not None and faults.active and faults.sync_jitter else 0.0


class LockstepClock:
    """Simulated time: a cycle starts as soon as the previous one is done.

    ``simulation`` (a :class:`~controller.fieldbus.simulation.BusSimulation`): its injected SYNC
    jitter delays each SYNC on the simulated bus time (:meth:`before_sync`)."""

    realtime = False
    #: Periods skipped: never, in simulated time
    overruns = 0

    def __init__(self, period: float, start: float = 0.0, simulation=None):
        self.period = period
        self.start = start
        self.k = 0
        self.simulation = simulation

    def before_sync(self, network) -> None:
        """Just before the SYNC goes out on ``network``: an injected jitter moves it later."""
        delay = _sync_delay(self.simulation)
        if delay:
            network.floor = max(network.floor, network.bus_time) + delay

    @property
    def time(self) -> float:
        """Bus time of the current cycle's start [s]."""
        return self.start + self.k * self.period

    def wait(self, idle=None) -> tuple[float, bool]:
        """(jitter [s], late) of the cycle about to start: always (0, False)."""
        return 0.0, False

    def advance(self) -> None:
        self.k += 1

    def statistics(self) -> ClockStatistics:
        return ClockStatistics()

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

    def __init__(self, period: float, late_tolerance: float = 0.001, simulation=None):
        #: The bus simulation whose injected SYNC jitter delays each SYNC (None: a real bus)
        self.simulation = simulation
        self.period = period
        self.late_tolerance = late_tolerance
        self.t0: float | None = None
        self.k = 0
        self.start = 0.0
        self.late_cycles = 0
        #: Late cycles whose wait began only after the deadline: the previous cycle's work (or
        #: a stall while it ran) overran; the others woke late (the OS, or the GIL, held them)
        self.late_after_work = 0
        #: The longest stretch of work between two waits: (wall [s], CPU of the thread [s]).
        #: CPU far below wall: the thread was held (preempted, or waiting for a lock), not busy.
        self.longest_work = (0.0, 0.0)
        #: Stretches of work longer than :data:`LONG_WORK`: the thread busy most of it (its CPU
        #: at least half the wall time), or held most of it
        self.long_works_busy = self.long_works_held = 0
        self._returned: tuple[float, float] | None = None
        self.overruns = 0
        self._jitter = WindowedPercentiles(JITTER_HISTORY)
        self._max_jitter = 0.0
        self._cycles = 0
        self._cached: tuple[float, tuple] | None = None
        self.histogram = [0] * HISTOGRAM_BINS

    @property
    def time(self) -> float:
        return self.start + self.k * self.period

    def rebase(self, start: float) -> None:
        self.start = start
        self.t0 = None
        self.k = 0

    def wait(self, idle=None) -> tuple[float, bool]:
        """Wait for this cycle's deadline; return (jitter [s], late).

        ``idle(seconds)`` passes the time until shortly before the deadline (default: sleep;
        the master receives frames meanwhile); the last ``SPIN`` seconds are spun.
        """
        now = time.perf_counter()
        if self.t0 is None:
            self.t0 = now
        deadline = self.t0 + self.k * self.period
        started_late = now > deadline + self.late_tolerance
        if self._returned is not None and now - self._returned[0] > LONG_WORK:
            work = (now - self._returned[0], time.thread_time() - self._returned[1])
            if work[1] >= 0.5 * work[0]:
                self.long_works_busy += 1
            else:
                self.long_works_held += 1
            if work[0] > self.longest_work[0]:
                self.longest_work = work
        if now > deadline + self.period:  # fell behind a whole period: skip, stay on the grid
            skipped = int((now - deadline) // self.period)
            self.overruns += skipped
            self.k += skipped
            deadline += skipped * self.period
        remaining = deadline - now
        if remaining > SPIN:
            (idle or _sleep)(remaining - SPIN)
        while time.perf_counter() < deadline:
            time.sleep(0)   # spin, but let the bus threads have the GIL
        jitter = time.perf_counter() - deadline
        self._jitter.add(jitter)
        self._cycles += 1
        self.histogram[min(int(jitter / HISTOGRAM_BIN), HISTOGRAM_BINS - 1) if jitter > 0 else 0] += 1
        if jitter > self._max_jitter:
            self._max_jitter = jitter
        self._returned = (time.perf_counter(), time.thread_time())
        late = jitter > self.late_tolerance
        if late:
            self.late_cycles += 1
            self.late_after_work += started_late
        return jitter, late

    def advance(self) -> None:
        self.k += 1

    def deadline_remaining(self) -> float:
        """Seconds left until the next cycle's deadline."""
        if self.t0 is None:
            return self.period
        return self.t0 + (self.k + 1) * self.period - time.perf_counter()

    def jitter_stats(self, fresh: bool = False) -> tuple[float, float, float, float]:
        """(p50, p99 over the last ``JITTER_HISTORY`` cycles, max since the start [s],
        share of all cycles on time). Recomputed at most every 0.2 s (a pendant polls it)
        unless ``fresh``."""
        now = time.perf_counter()
        if not fresh and self._cached is not None and now - self._cached[0] < 0.2:
            return self._cached[1]
        if not len(self._jitter):
            stats = (0.0, 0.0, 0.0, 1.0)
        else:
            p50, p99 = self._jitter.percentiles((50, 99))
            stats = (p50, p99, self._max_jitter, 1.0 - self.late_cycles / max(self._cycles, 1))
        self._cached = (now, stats)
        return stats

    def before_sync(self, network) -> None:
        """Just before the SYNC goes out: an injected jitter holds it back (busy, as a late
        interrupt would)."""
        delay = _sync_delay(self.simulation)
        if delay:
            end = time.perf_counter() + delay
            while time.perf_counter() < end:
                pass

    def statistics(self) -> ClockStatistics:
        return ClockStatistics(True, self.late_cycles, self.overruns, self.late_after_work, self.longest_work,
                               self.long_works_busy, self.long_works_held, list(self.histogram))

    def reset_statistics(self) -> None:
        """Forget jitters and late cycles so far (e.g. after start-up)."""
        self._jitter.clear()
        self._max_jitter = 0.0
        self._cycles = 0
        self.late_cycles = self.overruns = self.late_after_work = 0
        self.longest_work = (0.0, 0.0)
        self.long_works_busy = self.long_works_held = 0
        self._cached = None
        self.histogram = [0] * HISTOGRAM_BINS
