"""One session's CAN monitor: the frames its filter passes, thinned to what a screen shows.

The bus carries thousands of frames a second; a monitor on a terminal shows a screenful, a few
times a second, and its reader reads the tail. So the cabinet filters each session's frames
(candump's filter, :mod:`controller.runtime.wire.frame_filter`) and sends, with each state event
(the state rate), only the newest ``rows`` frames that passed since the last batch, with the
counters a trace tool shows: frames seen on the bus, frames that passed, and passing frames
left out (a trace's overrun counter). What a monitoring client costs no longer grows with the
bus load; its counters still count every frame.
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Any

from controller.errors import CommandError
from controller.runtime.wire.frame_filter import FrameFilter


class FrameWatch:
    """The filter, the newest passing frames not sent yet, and the counters of one session.

    Parameters
    ----------
    text : the candump filter as the client wrote it (parsed here: CommandError if it is wrong).
    rows : frames per batch at most (the monitor's rows), 1..
        :data:`~controller.runtime.wire.frame_filter.MAX_ROWS` (checked at the API's edge).
    """

    def __init__(self, text: str, rows: int):
        try:
            self.filter = FrameFilter.parse(text)
        except ValueError as exc:
            raise CommandError(f"monitor_frames: {exc}") from None
        self.text = text
        self._lock = threading.Lock()   # a resize (a command's thread) beside the publisher's take
        self._newest: deque[dict[str, Any]] = deque(maxlen=rows)
        self.seen = 0       # frames on the bus since the watch began
        self.passed = 0     # of those, the ones the filter passes
        self.left_out = 0   # passing frames never sent: more than `rows` came between two batches

    @property
    def rows(self) -> int:
        return self._newest.maxlen or 1

    def resized(self, rows: int) -> None:
        """Batches of at most ``rows`` frames from now on (the counters go on)."""
        with self._lock:
            if rows != self.rows:
                kept = list(self._newest)[-rows:]
                self.left_out += len(self._newest) - len(kept)
                self._newest = deque(kept, maxlen=rows)

    def take(self, frames: Any) -> None:
        """A batch of the bus's frames (``{"t", "id", "data", "dir"}`` each) as the kernel sent it."""
        if not isinstance(frames, list):
            return
        if self.filter.terms:
            passes = self.filter.passes
            passing = [f for f in frames if passes(f["id"])]
        else:
            passing = frames
        with self._lock:
            self.seen += len(frames)
            self.passed += len(passing)
            self.left_out += max(0, len(self._newest) + len(passing) - self.rows)
            self._newest.extend(passing)

    def batch(self) -> dict[str, Any] | None:
        """The next ``frames`` event's data (and the frames are sent), or None: no new frame passed."""
        with self._lock:
            if not self._newest:
                return None
            frames = list(self._newest)
            self._newest.clear()
            return {"frames": frames, "seen": self.seen, "passed": self.passed, "left_out": self.left_out,
                    "filter": self.text}
