"""A scrolling CAN frame monitor like candump, with candump's ``id:mask`` / ``id~mask`` filters.

Frames arrive in batches at thousands per second; the monitor keeps the last few thousand and
redraws the newest that pass the filter a few times a second (a terminal cannot show 3000
lines per second, and candump users read the tail anyway).
"""

from __future__ import annotations

from collections import deque
from itertools import islice
from dataclasses import dataclass
from typing import Any, Iterable

from rich.text import Text
from textual.widget import Widget


@dataclass(frozen=True)
class FrameFilter:
    """candump filter terms: ``id:mask`` passes when ``frame & mask == id & mask``,
    ``id~mask`` when it does not; a bare ``id`` is ``id:7FF``. Terms are OR-ed; none passes all."""

    terms: tuple[tuple[int, int, bool], ...] = ()

    @classmethod
    def parse(cls, text: str) -> "FrameFilter":
        terms = []
        for i, raw in enumerate(t.strip() for t in text.replace(" ", ",").split(",")):
            if not raw:
                continue
            invert = "~" in raw
            can_id, _, mask = raw.replace("~", ":").partition(":")
            try:
                terms.append((int(can_id, 16), int(mask, 16) if mask else 0x7FF, invert))
            except ValueError:
                raise ValueError(
                    f"filter term {i + 1} {raw!r}: write hex CAN ids as id, id:mask or id~mask (e.g. 181:7FF, 080~7FF)"
                ) from None
        return cls(tuple(terms))

    def passes(self, can_id: int) -> bool:
        if not self.terms:
            return True
        return any(((can_id & m) == (i & m)) != inv for i, m, inv in self.terms)


def _frame_id(frame: dict[str, Any]) -> int:
    value = frame.get("id", 0)
    return int(value, 16) if isinstance(value, str) else int(value)


def format_frame(frame: dict[str, Any]) -> Text:
    data = str(frame.get("data", ""))
    octets = [data[i : i + 2] for i in range(0, len(data), 2)]
    t = Text(no_wrap=True)
    t.append(f"({float(frame.get('t', 0.0)):10.4f})  ", style="grey62")
    direction = str(frame.get("dir", ""))
    t.append(f"{direction:2}  ", style="cyan" if direction == "rx" else "yellow")
    t.append(f"{_frame_id(frame):03X}", style="bold")
    t.append(f"   [{len(octets)}]  ")
    t.append(" ".join(octets).upper())
    return t


class FrameMonitor(Widget):
    """Shows the newest frames that pass :attr:`filter`."""

    DEFAULT_CSS = "FrameMonitor { height: 1fr; }"

    def __init__(self, keep: int = 4000, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._frames: deque[dict[str, Any]] = deque(maxlen=keep)
        self.filter = FrameFilter()
        self.paused = False
        self.received = 0
        self._dirty = False

    def on_mount(self) -> None:
        self.set_interval(0.2, self._redraw)

    def add(self, frames: Iterable[dict[str, Any]]) -> None:
        if self.paused:
            return
        before = len(self._frames)
        self._frames.extend(frames)
        self.received += max(0, len(self._frames) - before) or 1
        self._dirty = True

    def set_filter(self, text: str) -> None:
        self.filter = FrameFilter.parse(text)
        self.refresh()

    def clear(self) -> None:
        self._frames.clear()
        self.refresh()

    def _redraw(self) -> None:
        if self._dirty:
            self._dirty = False
            self.refresh()

    def shown(self) -> list[dict[str, Any]]:
        """The newest frames passing the filter, oldest first, as many as fit."""
        rows = max(self.size.height, 1)
        if not self.filter.terms:   # everything passes: the newest rows, nothing parsed
            return list(islice(reversed(self._frames), rows))[::-1]
        out: list[dict[str, Any]] = []
        for frame in reversed(self._frames):
            try:
                if self.filter.passes(_frame_id(frame)):
                    out.append(frame)
            except (TypeError, ValueError):
                continue
            if len(out) >= rows:
                break
        return out[::-1]

    def render(self) -> Text:
        frames = self.shown()
        if not frames:
            return Text("(no frames yet: the monitor shows the bus while this screen is open)", style="grey50")
        return Text("\n").join(format_frame(f) for f in frames)
