"""The hardware seam: what the motion kernel needs of the drives, and nothing more.

The kernel talks to its cell's master through :class:`DriveBus` only: one cycle (setpoints and
torque feed-forward out, feedback back), the CiA 402 power transitions, the alarms the bus
found (EMCY, heartbeats) and the clock's and bus's counters. The CANopen master
(:class:`controller.bus.master.CanopenMaster`) is one implementation; on the emulated bus it
co-simulates the drives behind the same calls, so the kernel cannot tell (and need not).
"""

from __future__ import annotations

import queue
from typing import Callable, Protocol

import numpy as np

from controller.bus.alarm_book import Alarm
from controller.bus.clock import ClockStatistics
from controller.bus.feedback import BusStatistics, Feedback


class DriveBus(Protocol):
    """The drives of one robot as the kernel sees them (six axes, joint units: rad, N m)."""

    #: The alarms the bus found, oldest first (EMCY frames, lost heartbeats)
    alarms: queue.Queue[Alarm]
    #: The feedback of the last cycle (or transition)
    feedback: Feedback | None

    @property
    def cycle_count(self) -> int: ...

    @property
    def overruns(self) -> int:
        """Periods the clock skipped so far (cheap: read every cycle)."""
        ...

    @property
    def plant_cpu_seconds(self) -> float:
        """CPU the co-simulated drives took in the cycling thread [s] (0 on a real bus)."""
        ...

    def cycle(self, q_target: np.ndarray | None = None, torque_offset: np.ndarray | None = None) -> Feedback:
        """One period: setpoints ``q_target`` (6,) [rad] and ``torque_offset`` (6,) [N m] out, SYNC,
        the feedback back (it waits for the period's deadline first)."""
        ...

    def enable(self) -> Feedback: ...

    def disable(self) -> Feedback: ...

    def quick_stop(self) -> None: ...

    def fault_reset(self) -> Feedback: ...

    def statistics(self) -> BusStatistics: ...

    def clock_statistics(self) -> ClockStatistics: ...

    def add_listener(self, listener: Callable) -> None:
        """``listener(msg)`` sees every frame sent and received (a monitoring session's tap)."""
        ...

    def remove_listener(self, listener: Callable) -> None: ...
