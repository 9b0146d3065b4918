"""The drives' own control cycle: when their axes step, with SYNC or without it.

A real drive runs its profile generators, its statusword and its event timers on a control
cycle of its own (here ``0x2012``, 1 ms by default) and its position loop follows either the
master's SYNC (cyclic synchronous modes, synchronous PDOs) or, where no SYNC paces it, its own
clock. The drive set's axis model steps one interpolation period ``T`` (0x60C2) at a time:

- **SYNC-paced**: while SYNC comes at least every ``T`` (within ``T/4``), or a co-simulating
  master steps the drives itself, the axes step at each SYNC, as a drive phase-locked to SYNC
  does (a master that sends SYNC faster than ``T`` on purpose, to run a simulation faster than
  real time, gets a step per SYNC); a SYNC more than ``T/2`` late lets the drive's own step go
  ahead without it;
- **free-running**: without SYNC, or with SYNC at another period, the axes step every ``T`` of
  the drive's own time (bus time in lockstep, wall time alone), from the last step on; CSP then
  interpolates the set-points over the SYNC interval actually observed (averaged over about
  eight SYNCs, so that one late SYNC does not make the axis lurch).

Within a step the profile generators advance in whole drive cycles (``T / cycle`` of them), so
profile position, velocity, homing and the stop ramps run on the drive's cycle, not the SYNC's.
Everything here is a deadline: the drive set asks :meth:`DriveClock.free_step_due` when to
step next instead of ticking every cycle, and a co-simulated cabinet pays nothing for it.
"""

from __future__ import annotations

#: tolerance of SYNC pacing as a share of the period
LOCK_TOLERANCE = 0.25
#: free-running steps a drive catches up at most; after a longer stall it starts afresh
MAX_CATCH_UP = 25
#: weight of the newest SYNC interval in the interval CSP interpolates over (an average over
#: about eight SYNCs, as a drive's SYNC PLL smooths the master's jitter)
INTERVAL_WEIGHT = 0.125
#: a SYNC interval this far (as a share) from the average is a new SYNC period: taken at once
NEW_PERIOD = 0.5


class DriveClock:
    """The step schedule of one drive set's axes (bus time [s])."""

    def __init__(self, period: float, cycle: float = 0.001):
        self.period = float(period)     # T: one axis step [s]
        self.cycle = float(cycle)       # the drives' control cycle [s]
        self.next_step: float | None = None   # when the next free-running step is due
        self.last_sync: float | None = None
        self.sync_interval: float | None = None   # the observed SYNC interval, averaged [s]
        self.locked = False             # SYNC comes every T: it paces the steps
        self.plant_time = 0.0           # sum of the steps taken [s]: the profile timers

    def set_period(self, period: float) -> None:
        self.period = float(period)
        self.locked = False

    @property
    def substeps(self) -> int:
        """Drive cycles per axis step (at least 1)."""
        return max(1, round(self.period / self.cycle))

    def on_sync(self, t: float, co_simulated: bool) -> bool:
        """A SYNC at ``t``: note its interval; whether the axes step at it (SYNC-paced)."""
        if self.last_sync is not None:
            interval = t - self.last_sync
            average = self.sync_interval
            if average is None or abs(interval - average) > NEW_PERIOD * average:
                self.sync_interval = interval if interval > 0.0 else None   # (two at one stamp)
            else:
                self.sync_interval = average + INTERVAL_WEIGHT * (interval - average)
            self.locked = interval <= (1.0 + LOCK_TOLERANCE) * self.period
        self.last_sync = t
        if co_simulated or self.locked:
            return True
        if self.next_step is None:       # the first SYNC after rest: start the schedule at it
            return True
        return False

    def free_step_due(self, co_simulated: bool) -> float | None:
        """Bus time at which the next free-running step runs, None if none is pending (a
        co-simulating master steps the drives itself)."""
        if co_simulated or self.next_step is None:
            return None
        grace = 0.5 * self.period if self.locked else 0.5 * self.cycle
        return self.next_step + grace

    def catch_up(self, now: float) -> None:
        """Behind by more than :data:`MAX_CATCH_UP` steps (the process stalled): skip them."""
        if self.next_step is not None and now - self.next_step > MAX_CATCH_UP * self.period:
            self.next_step = now

    def stepped(self, t: float, running: bool) -> None:
        """The axes stepped at ``t``; ``running``: some axis is powered, the schedule goes on."""
        self.plant_time += self.period
        self.next_step = t + self.period if running else None

    def arm(self, t: float) -> None:
        """An axis powered up: free-running steps start from ``t`` (if none are scheduled)."""
        if self.next_step is None:
            self.next_step = t

    def sync_stopped(self) -> None:
        """SYNC lost (or the master left): its pacing ends."""
        self.locked = False
