"""A scrolling CAN frame monitor like candump, with candump's ``id:mask`` / ``id~mask`` filters.

The bus carries thousands of frames a second; the controller applies the filter and sends with
each state event the newest frames that passed, at most a screenful (a terminal cannot show 3000
lines per second, and candump users read the tail anyway), and counts those it left out. The
monitor keeps what came in a bounded ring and redraws the newest that pass the filter (again:
the frames sent before a change of filter) a few times a second, only while it is shown.
Each row is formatted once into a strip and reused while it stays in view: a redraw costs the
rows that are new, not the whole screen of text.
"""

from __future__ import annotations

from collections import deque
from itertools import islice
from typing import Any, Callable, Iterable

from rich.segment import Segment
from rich.style import Style
from rich.text import Text
from textual.strip import Strip
from textual.widget import Widget

from controller.runtime.wire.frame_filter import FrameFilter

__all__ = ["FrameFilter", "FrameMonitor", "format_frame", "frame_parts"]

#: Seconds between two redraws while frames come in (2 Hz: the tail is read, not each frame).
REDRAW_PERIOD = 0.5


def _frame_id(frame: dict[str, Any]) -> int:
    value = frame.get("id", 0)
    return int(value, 16) if isinstance(value, str) else int(value)


def frame_parts(frame: dict[str, Any]) -> list[tuple[str, str]]:
    """One frame as candump writes it: (text, style) parts of ``(t)  dir  ID   [n]  octets``."""
    data = str(frame.get("data", ""))
    octets = [data[i : i + 2] for i in range(0, len(data), 2)]
    direction = str(frame.get("dir", ""))
    return [(f"({float(frame.get('t', 0.0)):10.4f})  ", "grey62"), (f"{direction:2}  ", "cyan" if direction == "rx" else "yellow"),
            (f"{_frame_id(frame):03X}", "bold"), (f"   [{len(octets)}]  " + " ".join(octets).upper(), "")]


def format_frame(frame: dict[str, Any]) -> Text:
    return Text.assemble(*frame_parts(frame), no_wrap=True)


class FrameMonitor(Widget):
    """Shows the newest frames that pass :attr:`filter`."""

    DEFAULT_CSS = "FrameMonitor { height: 1fr; }"

    def __init__(self, keep: int = 4000, on_redraw: Callable[[], None] | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.on_redraw = on_redraw   # called with each redraw (what goes with the rows is drawn in the same frame)
        self._frames: deque[dict[str, Any]] = deque(maxlen=keep)
        self.filter = FrameFilter()
        self.filter_text = ""   # the filter as written (the controller applies it too)
        self.paused = False
        self.received = 0
        self._dirty = False
        self._strips: dict[int, tuple[dict[str, Any], Strip]] = {}   # id -> (frame, its row) of the rows in view
        self._rows: list[Strip] = []
        self._styles_base: Style | None = None    # the widget's colours the part styles are combined with
        self._styles: dict[str, Style] = {}

    def on_mount(self) -> None:
        self.set_interval(REDRAW_PERIOD, self._redraw)

    def add(self, frames: Iterable[dict[str, Any]]) -> None:
        if self.paused:
            return
        before = len(self._frames)
        self._frames.extend(frames)
        self.received += max(0, len(self._frames) - before) or 1
        self._dirty = True

    def set_filter(self, text: str) -> None:
        self.filter = FrameFilter.parse(text)
        self.filter_text = text
        self._relayout()

    def clear(self) -> None:
        self._frames.clear()
        self._relayout()

    def _redraw(self) -> None:
        if self._dirty and self.screen.is_current:
            self._dirty = False
            self._relayout()

    def _relayout(self) -> None:
        """Pick the rows to show now and repaint; strips of rows still in view are kept."""
        rows = self.shown()
        width = self.size.width
        base = self.rich_style   # once per redraw: working out the widget's colours costs more than a row
        if self._styles_base != base:
            self._styles_base, self._styles = base, {}
        strips: dict[int, tuple[dict[str, Any], Strip]] = {}
        for frame in rows:
            kept = self._strips.get(id(frame))
            if kept is not None and kept[0] is frame and kept[1].cell_length == width:
                strips[id(frame)] = kept
            else:
                strips[id(frame)] = (frame, self._frame_strip(frame, width, base))
        self._strips = strips
        self._rows = [strips[id(f)][1] for f in rows]
        self.refresh()
        if self.on_redraw is not None:
            self.on_redraw()

    def _frame_strip(self, frame: dict[str, Any], width: int, base: Style) -> Strip:
        """A frame's row as segments in the widget's colours ``base`` (no Text to lay out: a
        redraw formats a screenful of new rows)."""
        segments = []
        for text, name in frame_parts(frame):
            style = self._styles.get(name)
            if style is None:
                style = self._styles[name] = base + Style.parse(name) if name else base
            segments.append(Segment(text, style))
        return Strip(segments).crop_extend(0, width, base)

    def _strip(self, text: Text, width: int) -> Strip:
        base = self.rich_style   # the widget's colours under the row's own
        return Strip(text.render(self.app.console)).apply_style(base).crop_extend(0, width, base)

    def on_resize(self) -> None:
        self._relayout()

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

    def render_line(self, y: int) -> Strip:
        width = self.size.width
        if not self._rows:
            if y == 0:
                return self._strip(Text("(no frames yet: the monitor shows the bus while this screen is open)", style="grey50"), width)
            return Strip.blank(width, self.rich_style)
        return self._rows[y] if y < len(self._rows) else Strip.blank(width, self.rich_style)
