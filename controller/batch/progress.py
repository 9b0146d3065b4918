"""The batch's progress line on the terminal: jobs done, running, failed, time left.

On a terminal the line is redrawn in place (carriage return, at most a few times a second); in
a CI log (not a terminal) a line is printed at most every :data:`LOG_EVERY` seconds and once at
the end, so a log of a thousand jobs is not a thousand lines. The time left is the wall time per
job that ran so far times the jobs still to run (cached jobs take none).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import TextIO

#: Seconds between two progress lines in a log that is not a terminal.
LOG_EVERY = 10.0
#: Seconds between two redraws on a terminal.
REDRAW_EVERY = 0.2


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    return f"{h}:{rest // 60:02d}:{rest % 60:02d}" if h else f"{rest // 60}:{rest % 60:02d}"


@dataclass
class Progress:
    """Counts of a batch; ``to_run`` are the jobs not answered from the cache."""

    total: int
    to_run: int = 0
    done: int = 0         # finished, passed or not (cached ones included)
    failed: int = 0       # finished and not passed
    cached: int = 0
    running: int = 0
    started: float = field(default_factory=time.perf_counter)
    ran: int = 0          # finished among to_run

    def finished(self, passed: bool, cached: bool = False) -> None:
        self.done += 1
        self.failed += 0 if passed else 1
        if cached:
            self.cached += 1
        else:
            self.ran += 1

    def time_left(self, now: float | None = None) -> float | None:
        """Seconds left (None until one job has run); 0 when none is left to run."""
        left = self.to_run - self.ran
        if left <= 0:
            return 0.0
        if self.ran == 0:
            return None
        elapsed = (time.perf_counter() if now is None else now) - self.started
        return elapsed / self.ran * left

    def line(self) -> str:
        left = self.time_left()
        eta = "time left unknown" if left is None else f"{_clock(left)} left"
        cached = f", {self.cached} cached" if self.cached else ""
        return (f"batch: {self.done}/{self.total} done{cached}, {self.running} running, "
                f"{self.failed} failed, {eta}")


class ProgressLine:
    """Shows a :class:`Progress` on ``stream`` (stderr by default); :meth:`close` ends the line."""

    def __init__(self, progress: Progress, stream: TextIO | None = None, enabled: bool = True):
        self.progress = progress
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last = -1e9
        self._width = 0

    def show(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self._last < (REDRAW_EVERY if self.tty else LOG_EVERY):
            return
        self._last = now
        text = self.progress.line()
        if self.tty:
            self.stream.write("\r" + text.ljust(self._width))
            self._width = len(text)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        self.show(force=True)
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()
