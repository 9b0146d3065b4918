"""The master's alarm book: EMCY frames and its own findings, as :class:`Alarm` s.

New alarms go to a queue (for a cyclic consumer such as the runtime) and to callbacks; the
active ones are kept until the axis is reset (or the drive sends an EMCY error reset).
"""

from __future__ import annotations

import queue
import threading

from controller.bus.feedback import Alarm, emcy_meaning


class AlarmBook:
    """Alarms of one master; thread-safe."""

    def __init__(self) -> None:
        self.queue: queue.Queue[Alarm] = queue.Queue()
        self._callbacks: list = []
        self._active: list[Alarm] = []
        self._lock = threading.Lock()

    def add_callback(self, callback) -> None:
        self._callbacks.append(callback)

    def on_emcy(self, axis: int, entry, time: float) -> None:
        """An EMCY (canopen ``EmcyError``) of ``axis``; code 0 (error reset) clears its EMCY alarms."""
        if entry.code == 0:
            with self._lock:
                self._active = [a for a in self._active if a.axis != axis or a.source != "emcy"]
            return
        self.raise_alarm(Alarm(axis, entry.code, emcy_meaning(entry.code), time, "emcy",
                               entry.register, bytes(entry.data)))

    def raise_alarm(self, alarm: Alarm) -> None:
        with self._lock:
            self._active.append(alarm)
        self.queue.put(alarm)
        for callback in list(self._callbacks):
            callback(alarm)

    def clear(self, axes) -> None:
        """Forget the active alarms of ``axes`` (1-based)."""
        axes = set(axes)
        with self._lock:
            self._active = [a for a in self._active if a.axis not in axes]

    @property
    def active(self) -> list[Alarm]:
        with self._lock:
            return list(self._active)

    @property
    def oldest(self) -> Alarm | None:
        with self._lock:
            return self._active[0] if self._active else None

    def last_code(self, axis: int) -> int | None:
        """The code of the newest active alarm of ``axis``, if any."""
        with self._lock:
            return next((a.code for a in reversed(self._active) if a.axis == axis), None)
