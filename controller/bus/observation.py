"""What a :class:`~controller.bus.master.CanopenMaster` tells its owner between cycles.

Bus time, alarms (active, the oldest, callbacks), frame listeners, clock and bus statistics:
read-only views of the master's parts (its clock, network, simulation and alarm book), in a
class of their own so that the master's module holds what it does (boot, steer, cycle) and
this one what it shows. :class:`MasterObservation` is a base of ``CanopenMaster`` and reads
the attributes its ``__init__`` sets.
"""

from __future__ import annotations

from controller.bus.clock import ClockStatistics, RealtimeClock
from controller.bus.feedback import Alarm, BusStatistics
from controller.fieldbus.faults import FaultInjector


class MasterObservation:
    """The master's observation API (see ``controller/bus/API.md``)."""

    @property
    def time(self) -> float:
        """Bus time [s]: simulated in lockstep, since the first cycle's deadline in realtime."""
        return self.clock.time

    @property
    def cycle_count(self) -> int:
        return self._stats.cycles

    @property
    def faults(self) -> FaultInjector:
        """The bus's fault injector (the simulation's: the same object as the drives')."""
        return self.simulation.faults

    @property
    def plant_cpu_seconds(self) -> float:
        """CPU time the simulated nodes took in the cycling thread [s] (a real cabinet's would
        not include them)."""
        return self.simulation.cpu_seconds

    @property
    def active_alarms(self) -> list[Alarm]:
        return self._alarms.active

    @property
    def fault(self) -> Alarm | None:
        """The oldest active alarm, or None: the master is in a fault state while there is one
        (``str(master.fault)`` names the axis, the code and its meaning)."""
        return self._alarms.oldest

    def add_alarm_callback(self, callback) -> None:
        """``callback(alarm)``, called from the thread that receives (usually the cycling one)."""
        self._alarms.add_callback(callback)

    def add_listener(self, listener) -> None:
        """A ``can.Listener`` (or a callable) that sees every frame sent and received."""
        tap = listener if callable(listener) and not hasattr(listener, "on_message_received") \
            else listener.on_message_received
        self._listeners[id(listener)] = tap
        self.network.taps.append(tap)

    def remove_listener(self, listener) -> None:
        tap = self._listeners.pop(id(listener), None)
        if tap is not None and tap in self.network.taps:
            self.network.taps.remove(tap)

    @property
    def overruns(self) -> int:
        """Periods the clock skipped so far (0 in lockstep): read every cycle, so no copy."""
        return self.clock.overruns

    def clock_statistics(self) -> ClockStatistics:
        """The cycle clock's counters (late cycles, overruns, jitter histogram)."""
        return self.clock.statistics()

    def statistics(self) -> BusStatistics:
        """A snapshot of the counters (see :class:`BusStatistics`)."""
        s = self._stats
        s.frames_tx, s.frames_rx = self.network.tx_frames, self.network.rx_frames
        if isinstance(self.clock, RealtimeClock):
            s.jitter_p50, s.jitter_p99, s.jitter_max, _ = self.clock.jitter_stats()
            s.late_cycles, s.overruns = self.clock.late_cycles, self.clock.overruns
        if s.cycles:
            s.frames_per_s = (s.frames_tx + s.frames_rx) / max(self.time, self.period)
        return BusStatistics(**{**s.__dict__, "warnings": list(s.warnings)})
