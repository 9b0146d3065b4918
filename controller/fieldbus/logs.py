"""Opt-in bus logs in formats standard tools read: candump ``.log``, Vector ``.asc``, ``.blf``.

Written with python-can's own writers; read back with ``can.LogReader``. Frames are written as
the master sees them (sent: ``T``, received: ``R``) with bus-time stamps, so a lockstep run
gives the same candump file every time.
"""

from __future__ import annotations

import threading
from pathlib import Path

import can

from controller.errors import BusConfigError

WRITERS = {".log": can.CanutilsLogWriter, ".asc": can.ASCWriter, ".blf": can.BLFWriter}


class BusLog:
    """A log file open for writing; a tap (``log(msg)``) for :class:`CellNetwork`."""

    def __init__(self, path, channel: str = "can0"):
        self.path = Path(path)
        writer = WRITERS.get(self.path.suffix.lower())
        if writer is None:
            raise BusConfigError(f"bus log {self.path}: unknown format {self.path.suffix!r}; "
                                 f"use one of {', '.join(WRITERS)}")
        try:
            self._writer = writer(self.path)
        except OSError as exc:
            raise BusConfigError(f"bus log {self.path}: cannot open for writing: {exc}") from exc
        self.channel = channel
        self._lock = threading.Lock()
        self._closed = False

    def __call__(self, msg: can.Message) -> None:
        copy = can.Message(timestamp=msg.timestamp, arbitration_id=msg.arbitration_id,
                           is_extended_id=msg.is_extended_id, is_remote_frame=msg.is_remote_frame,
                           data=msg.data, channel=self.channel, is_rx=msg.is_rx, check=False)
        with self._lock:
            if not self._closed:
                self._writer.on_message_received(copy)

    def close(self) -> None:
        """Flush and close (idempotent)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            self._writer.stop()
