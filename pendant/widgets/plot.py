"""A braille time plot: several series over the last seconds, with a y scale and a legend."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rich.style import Style
from rich.text import Text

from pendant.widgets.braille import BrailleCanvas
from pendant.widgets.drawn_lines import DrawnLines, Run

SERIES_COLORS = ("red", "green", "dodger_blue1", "yellow", "magenta", "cyan")


@dataclass
class Series:
    label: str
    color: str
    y: np.ndarray  # (N,)


class TimePlot(DrawnLines):
    """``t (N,)`` seconds against one or more ``Series``; the x axis spans ``window`` seconds."""

    DEFAULT_CSS = "TimePlot { height: 1fr; min-height: 5; }"

    def __init__(self, title: str, unit: str, window: float = 10.0, **kwargs) -> None:
        super().__init__(**kwargs)
        self.title = title
        self.unit = unit
        self.window = window
        self._t = np.zeros(0)
        self._series: list[Series] = []
        self._key: tuple | None = None

    def set_data(self, t: np.ndarray, series: list[Series]) -> None:
        """New data; repainted only if the picture changes (flat lines that only move on in
        time look the same: nothing is drawn then)."""
        t = np.asarray(t, dtype=float)
        key = (t.size > 0, tuple((s.label, s.y.size > 0 and float(np.min(s.y)), s.y.size > 0 and float(np.max(s.y)), s.y.size > 0 and float(s.y[-1])) for s in series))
        flat = all(s.y.size == 0 or float(np.ptp(s.y)) == 0.0 for s in series)
        self._t = t
        self._series = series
        if flat and key == self._key:
            return
        self._key = key
        self.redraw()

    def draw(self, width: int, height: int) -> list[list[Run]]:
        w, h = max(width, 12), max(height, 3)
        margin = 8
        canvas = BrailleCanvas(w - margin, h - 1)
        t = self._t
        ys = [s.y for s in self._series if s.y.size == t.size and t.size]
        if ys:
            lo = float(min(np.min(y) for y in ys))
            hi = float(max(np.max(y) for y in ys))
        else:
            lo, hi = -1.0, 1.0
        if hi - lo < 1e-6:
            lo, hi = lo - 1.0, hi + 1.0
        pad = 0.05 * (hi - lo)
        lo, hi = lo - pad, hi + pad
        t_end = float(t[-1]) if t.size else 0.0
        x = (t - (t_end - self.window)) / self.window * (canvas.dots_x - 1)
        if lo < 0 < hi:  # zero line
            zy = (hi - 0.0) / (hi - lo) * (canvas.dots_y - 1)
            canvas.line(0, zy, canvas.dots_x - 1, zy, "grey30")
        for s in self._series:
            if s.y.size != t.size or not t.size:
                continue
            y = (hi - s.y) / (hi - lo) * (canvas.dots_y - 1)
            canvas.polyline(x, y, s.color)
        legend = Text(f"{self.title} [{self.unit}]  ", style="bold")
        for s in self._series:
            legend.append(f"{s.label} ", style=s.color)
        legend.append(f"  last {self.window:g} s")
        legend.truncate(w, overflow="ellipsis")  # the title never wraps into the plot
        out: list[list[Run]] = [[(seg.text, seg.style) for seg in legend.render(self.app.console)]]
        label_style = Style.parse("grey62")
        rows = canvas.runs()
        for i, row in enumerate(rows):
            if i == 0:
                label = f"{hi:7.1f} "
            elif i == len(rows) - 1:
                label = f"{lo:7.1f} "
            else:
                label = " " * (margin - 1) + "│"
            out.append([(label[:margin].rjust(margin), label_style), *row])
        return out
