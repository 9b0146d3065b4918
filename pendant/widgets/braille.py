"""A braille-dot canvas: each terminal cell holds 2 x 4 dots (Unicode U+2800 block).

Pure drawing, no Textual: lines and points in dot coordinates (x right, y down), rendered to
Rich ``Text`` lines with one colour per cell (the last one drawn wins, as in drawille).
"""

from __future__ import annotations

import numpy as np
from rich.style import Style
from rich.text import Text

# bit of dot (row 0..3, column 0..1) inside one braille cell
_BITS = np.array([[0x01, 0x08], [0x02, 0x10], [0x04, 0x20], [0x40, 0x80]], dtype=np.uint8)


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
        if not np.all(np.isfinite([x0, y0, x1, y1])):
            return
        n = int(max(abs(x1 - x0), abs(y1 - y0))) + 2
        if n > 4 * (self.dots_x + self.dots_y):  # clip absurd lengths cheaply
            n = 4 * (self.dots_x + self.dots_y)
        s = np.linspace(0.0, 1.0, n)
        self.points(x0 + (x1 - x0) * s, y0 + (y1 - y0) * s, color)

    def polyline(self, x: np.ndarray, y: np.ndarray, color: str = "white") -> None:
        """Connected segments through ``x (N,)``, ``y (N,)``."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.size == 1:
            self.points(x, y, color)
        for i in range(x.size - 1):
            self.line(x[i], y[i], x[i + 1], y[i + 1], color)

    def text(self, col: int, row: int, label: str, color: str = "white") -> None:
        """Write plain characters over the dots, starting at cell (col, row)."""
        for i, ch in enumerate(label):
            if 0 <= col + i < self.width and 0 <= row < self.height:
                self._text[(col + i, row)] = (ch, color)

    def to_lines(self) -> list[Text]:
        """One Rich ``Text`` per cell row."""
        styles = [Style(color=c) for c in self._palette]
        lines: list[Text] = []
        for r in range(self.height):
            line = Text(no_wrap=True, overflow="crop")
            for c in range(self.width):
                if (c, r) in self._text:
                    ch, color = self._text[(c, r)]
                    line.append(ch, Style(color=color))
                    continue
                bits = int(self._bits[r, c])
                ci = int(self._color[r, c])
                line.append(chr(0x2800 + bits) if bits else " ", styles[ci] if ci >= 0 and bits else None)
            lines.append(line)
        return lines

    def render(self) -> Text:
        return Text("\n", no_wrap=True).join(self.to_lines())
