"""A braille-dot canvas: each terminal cell holds 2 x 4 dots (Unicode U+2800 block).

Pure drawing, no Textual: lines and points in dot coordinates (x right, y down), rendered to
Rich ``Text`` lines with one colour per cell (the last one drawn wins, as in drawille).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from rich.style import Style
from rich.text import Text

# bit of dot (row 0..3, column 0..1) inside one braille cell
_BITS = np.array([[0x01, 0x08], [0x02, 0x10], [0x04, 0x20], [0x40, 0x80]], dtype=np.uint8)


@lru_cache(maxsize=64)
def _style(color: str) -> Style:
    return Style(color=color)


class BrailleCanvas:
    """A ``width`` x ``height`` cell canvas with ``2 width`` x ``4 height`` dots."""

    def __init__(self, width: int, height: int) -> None:
        if width < 1 or height < 1:
            raise ValueError(f"canvas needs at least 1x1 cells, got {width}x{height}")
        self.width = width
        self.height = height
        self.dots_x = 2 * width
        self.dots_y = 4 * height
        self._bits = np.zeros((height, width), dtype=np.uint8)
        self._color = np.full((height, width), -1, dtype=np.int16)
        self._palette: list[str] = []
        self._text: dict[tuple[int, int], tuple[str, str]] = {}

    def _color_index(self, color: str) -> int:
        try:
            return self._palette.index(color)
        except ValueError:
            self._palette.append(color)
            return len(self._palette) - 1

    def points(self, x: np.ndarray, y: np.ndarray, color: str = "white") -> None:
        """Set dots at ``x (N,)``, ``y (N,)`` (dot units; out-of-canvas dots are dropped)."""
        xi = np.rint(np.asarray(x, dtype=float)).astype(int)
        yi = np.rint(np.asarray(y, dtype=float)).astype(int)
        keep = (xi >= 0) & (xi < self.dots_x) & (yi >= 0) & (yi < self.dots_y)
        xi, yi = xi[keep], yi[keep]
        if xi.size == 0:
            return
        cx, cy = xi // 2, yi // 4
        np.bitwise_or.at(self._bits, (cy, cx), _BITS[yi % 4, xi % 2])
        self._color[cy, cx] = self._color_index(color)

    def line(self, x0: float, y0: float, x1: float, y1: float, color: str = "white") -> None:
        """A straight line of dots from (x0, y0) to (x1, y1)."""
        self.polyline(np.array([x0, x1], dtype=float), np.array([y0, y1], dtype=float), color)

    def polyline(self, x: np.ndarray, y: np.ndarray, color: str = "white") -> None:
        """Connected segments through ``x (N,)``, ``y (N,)`` (dot units); a segment with a
        non-finite end is left out. All segments' dots in one vectorised pass: a plot's
        thousands of segments cost a few numpy calls, not a loop of thousands."""
        x = np.asarray(x, dtype=float).ravel()
        y = np.asarray(y, dtype=float).ravel()
        if x.size == 1:
            self.points(x, y, color)
        if x.size < 2:
            return
        x0, y0, x1, y1 = x[:-1], y[:-1], x[1:], y[1:]
        finite = np.isfinite(x0) & np.isfinite(y0) & np.isfinite(x1) & np.isfinite(y1)
        x0, y0, x1, y1 = x0[finite], y0[finite], x1[finite], y1[finite]
        if x0.size == 0:
            return
        # dots per segment, as many as its longer extent (+2), at most a few canvas perimeters
        n = np.minimum(np.maximum(np.abs(x1 - x0), np.abs(y1 - y0)).astype(np.int64) + 2, 4 * (self.dots_x + self.dots_y))
        ends = np.cumsum(n)
        seg = np.repeat(np.arange(n.size), n)
        k = np.arange(seg.size) - np.repeat(ends - n, n)   # 0 .. n-1 within each segment
        s = k * (1.0 / (n - 1))[seg]
        s[ends - 1] = 1.0                                   # each segment ends on its end point
        self.points(x0[seg] + (x1 - x0)[seg] * s, y0[seg] + (y1 - y0)[seg] * s, color)

    def text(self, col: int, row: int, label: str, color: str = "white") -> None:
        """Write plain characters over the dots, starting at cell (col, row)."""
        for i, ch in enumerate(label):
            if 0 <= col + i < self.width and 0 <= row < self.height:
                self._text[(col + i, row)] = (ch, color)

    def runs(self) -> list[list[tuple[str, Style | None]]]:
        """Per cell row, its runs of cells of one colour: ``(characters, style)`` (found with
        numpy over the whole canvas: a redraw costs its runs, not one step per cell)."""
        lit = self._bits > 0
        chars = np.where(lit, self._bits.astype(np.uint32) + 0x2800, 0x20).astype("<u4")   # UTF-32-LE code points
        codes = np.where(lit, self._color, -1).astype(np.int32)   # the palette entry of each cell, -1 blank
        palette = list(self._palette)
        text_codes: dict[str, int] = {}   # text: entries of their own, never merged with dots
        for (c, r), (ch, color) in self._text.items():
            chars[r, c] = ord(ch)
            if color not in text_codes:
                text_codes[color] = len(palette)
                palette.append(color)
            codes[r, c] = text_codes[color]
        flat = codes.ravel()
        starts_mask = np.ones(flat.size, dtype=bool)
        starts_mask[1:] = flat[1:] != flat[:-1]
        starts_mask[:: self.width] = True        # every row starts a run
        starts = np.flatnonzero(starts_mask)
        ends = np.append(starts[1:], flat.size)
        text = chars.tobytes().decode("utf-32-le")
        styles: list[Style | None] = [None, *(_style(color) for color in palette)]   # styles[code + 1]
        rows: list[list[tuple[str, Style | None]]] = [[] for _ in range(self.height)]
        for a, b, code in zip(starts.tolist(), ends.tolist(), flat[starts].tolist()):
            rows[a // self.width].append((text[a:b], styles[code + 1]))
        return rows

    def copy(self) -> "BrailleCanvas":
        """A canvas with the same dots, colours and text (a drawing's fixed background, drawn once)."""
        other = BrailleCanvas(self.width, self.height)
        other._bits, other._color = self._bits.copy(), self._color.copy()
        other._palette, other._text = list(self._palette), dict(self._text)
        return other

    def to_lines(self) -> list[Text]:
        """One Rich ``Text`` per cell row, one span per run of cells of one colour."""
        return [Text.assemble(*runs, no_wrap=True, overflow="crop") for runs in self.runs()]

    def render(self) -> Text:
        return Text("\n", no_wrap=True).join(self.to_lines())
