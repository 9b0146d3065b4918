"""What the kernel tells about itself: state events, CAN frames, the recorder, statistics.

:class:`Observation` owns the state events' rate, the frame tap a monitoring session asks for,
the :class:`~controller.runtime.kernel.recorder.Recorder`, how long each command held the
kernel's thread, and the garbage collector's pauses; its methods are the observation commands
of the command table (``get_statistics``, ``recording``, the internal ``watched``,
``frame_tap``, ``refresh_state``, ``loaded_modules``). Nothing here moves the robot.
"""

from __future__ import annotations

import os
import sys
from collections import deque

import numpy as np

from controller.bus.clock import HISTOGRAM_BIN
from controller.runtime.kernel.recorder import Recorder
from controller.runtime.kernel.alarm_list import AlarmNote
from controller.runtime.kernel.safety import LATE_WINDOW, Verdict

#: Snapshot ("state" event) rate [Hz] in controller time.
STATE_RATE = 20.0
#: The rate while no session listens (the realtime port says so): the service side keeps a
#: recent state for the first session, every command's reply carries a fresh one anyway [Hz].
UNWATCHED_STATE_RATE = 1.0
#: Frames kept for a monitoring session between two state events.
MAX_FRAMES = 5000


class CommandTimes:
    """Per kernel command: how often it ran, and its longest run [s] (wall, and CPU of the
    thread): a command runs between two cycles, so one that takes long delays the next one
    (servo_on and reset run bus cycles of their own, so their wall time is no delay)."""

    def __init__(self) -> None:
        self._times: dict[str, list] = {}

    def add(self, name: str, wall: float, cpu: float) -> None:
        entry = self._times.get(name)
        if entry is None:
            entry = self._times[name] = [0, 0.0, 0.0]
        entry[0] += 1
        if wall > entry[1]:
            entry[1], entry[2] = wall, cpu

    def slowest(self, count: int = 5) -> list[dict]:
        """The ``count`` commands of the longest single runs, longest first."""
        rows = sorted(self._times.items(), key=lambda kv: -kv[1][1])[:count]
        return [{"command": name, "runs": n, "longest_ms": [round(wall * 1e3, 3), round(cpu * 1e3, 3)]}
                for name, (n, wall, cpu) in rows]


class Observation:
    """The kernel's observers (see the module docstring).

    Parameters
    ----------
    kernel : the MotionKernel observed (read only: its clock, feedback, alarms, statistics).
    """

    def __init__(self, kernel):
        self.kernel = kernel
        self.recorder = Recorder()
        self.command_times = CommandTimes()
        #: The garbage collector's pauses in the kernel's own process (None in-process)
        self.collector_pauses = None
        self.state_rate = STATE_RATE
        self.frames: deque[dict] | None = None     # collected while a session monitors frames
        self._frame_tap = None
        self._next_snapshot = 0.0

    def after_cycle(self, fb) -> None:
        """Once per period, after the drives answered: the recorder, and the state event (with
        the frames since the last one) when it is due."""
        k = self.kernel
        self.recorder.record(k, fb)
        if k.time + 1e-9 >= self._next_snapshot:
            self._next_snapshot = k.time + 1.0 / self.state_rate
            if self.frames:
                batch = [self.frames.popleft() for _ in range(len(self.frames))]
                k.emit("frames", batch)
            k.emit("state", k.raw_state())

    # --- commands ---------------------------------------------------------------------------

    def watched(self, on: bool) -> dict:
        """Some session listens to state events (``on``): :data:`STATE_RATE` (the next cycle
        sends one), or none: :data:`UNWATCHED_STATE_RATE` (internal: the realtime port's hub
        says so)."""
        self.state_rate = STATE_RATE if on else UNWATCHED_STATE_RATE
        if on:
            self._next_snapshot = self.kernel.time
        return {}

    def refresh_state(self) -> dict:
        """Nothing: its reply carries the kernel's present raw state, as every reply does (internal:
        a new session's first snapshot is fresh even while the state came slowly)."""
        return {}

    def loaded_modules(self) -> list[str]:
        """The ``controller`` modules loaded in the kernel's process, sorted (internal: the kernel
        promises never to parse or plan, and loads none of the packages that do)."""
        return sorted(name for name in sys.modules if name == "controller" or name.startswith("controller."))

    def frame_tap(self, on: bool) -> dict:
        """Collect the bus's frames for the ``frames`` events (``on``), or stop (internal: the
        service's hub says whether any session monitors them)."""
        master = self.kernel.master
        if on and self._frame_tap is None:
            self.frames = deque(maxlen=MAX_FRAMES)
            frames = self.frames

            def tap(msg) -> None:
                frames.append({"t": round(msg.timestamp, 6), "id": msg.arbitration_id,
                               "data": msg.data.hex(), "dir": "rx" if msg.is_rx else "tx"})

            self._frame_tap = tap
            master.add_listener(tap)
        elif not on and self._frame_tap is not None:
            master.remove_listener(self._frame_tap)
            self._frame_tap = None
            self.frames = None
        return {}

    def recording(self, start: bool | None = None) -> dict:
        """Start/stop the recorder (``start``) or get what it kept (``None``)."""
        k = self.kernel
        if start is True:
            self.recorder.start()
            return {}
        if start is False:
            self.recorder.stop()
            return {}
        return {"arrays": self.recorder.arrays(), "max_following_error": self.recorder.max_following_error.copy(),
                "cycles": k.master.cycle_count, "alarms": k.alarms.snapshot(), "message": k.supervisor.last_message,
                "position": np.asarray(k.feedback.position, dtype=float).copy()}

    def get_statistics(self) -> dict:
        k = self.kernel
        clock = k.master.clock_statistics()
        return {"cycles": k.master.cycle_count, "late_cycles": clock.late_cycles, "overruns": clock.overruns,
                "late_after_work": clock.late_after_work,
                "longest_work_ms": [round(v * 1e3, 3) for v in clock.longest_work],
                "long_works": [clock.long_works_busy, clock.long_works_held],
                "late_alarm_window": LATE_WINDOW,
                "bin_ms": HISTOGRAM_BIN * 1e3, "jitter_histogram": clock.histogram,
                "plant_cpu_seconds": float(k.master.plant_cpu_seconds), "time": k.time,
                "gc": self.collector_pauses.as_dict() if self.collector_pauses is not None else None,
                "slowest_commands": self.command_times.slowest(), "pid": os.getpid()}

    def service_warning(self, code: int, text: str, axis: int | None = None) -> dict:
        """A finding of the service side (at start: stored drive parameters) as a warning alarm,
        raised by the alarm list's owner (no stop)."""
        self.kernel.carry_out(Verdict(None, alarms=(AlarmNote(code, text, self.kernel.time, axis, "warning"),)))
        return {}
