"""The pendant's event log: one time base (wall-clock hh:mm:ss.mmm), each event once.

The controller sends an ``alarm`` event and a ``log`` line for the same alarm, and an operator
who presses a key twice gets the same line twice: both become one entry here (a repeat within
:data:`REPEAT_WINDOW` counts up on the entry instead of adding one). Times are the controller's
``wall`` field (Unix s) where it sends one, else the pendant's clock when the event arrived.
"""

from __future__ import annotations

import re
import time
from collections import deque
from dataclasses import dataclass
from typing import Iterator

REPEAT_WINDOW = 2.0  # s: the same text again within this is the same event
_ALARM_PREFIX = re.compile(r"^alarm\s+", re.IGNORECASE)


def clock_text(wall: float) -> str:
    """``hh:mm:ss.mmm`` in local time."""
    whole = int(wall)
    return time.strftime("%H:%M:%S", time.localtime(whole)) + f".{int((wall - whole) * 1000):03d}"


@dataclass
class Entry:
    seq: int  # increases by one per new entry (screens append what they have not shown)
    wall: float
    text: str
    kind: str  # "alarm", "log" or "pendant" (said by the pendant itself)
    count: int = 1

    def line(self) -> str:
        repeat = f"  (×{self.count})" if self.count > 1 else ""
        return f"{clock_text(self.wall)}  {self.text}{repeat}"


def _key(text: str) -> str:
    return " ".join(_ALARM_PREFIX.sub("", text).lower().split())


class EventLog:
    """The last ``keep`` entries, oldest first."""

    def __init__(self, keep: int = 500) -> None:
        self._entries: deque[Entry] = deque(maxlen=keep)
        self._seq = 0
        self.changed = 0  # bumped when an entry already shown changes (a repeat counted)

    def add(self, wall: float, text: str, kind: str = "log") -> Entry:
        """Add an event, or count it on the entry it repeats (an alarm's log line is its alarm)."""
        key = _key(text)
        for entry in reversed(self._entries):
            if wall - entry.wall > REPEAT_WINDOW:
                break
            if _key(entry.text) == key:
                if {entry.kind, kind} == {"alarm", "log"}:  # the alarm and its log line: one event
                    if kind == "alarm":
                        entry.kind, entry.text = "alarm", text
                        self.changed += 1
                    return entry
                entry.count += 1
                self.changed += 1
                return entry
        self._seq += 1
        entry = Entry(self._seq, wall, text, kind)
        self._entries.append(entry)
        return entry

    def __iter__(self) -> Iterator[Entry]:
        return iter(list(self._entries))

    def __len__(self) -> int:
        return len(self._entries)

    def after(self, seq: int) -> list[Entry]:
        """The entries newer than ``seq``, oldest first."""
        return [e for e in self._entries if e.seq > seq]
