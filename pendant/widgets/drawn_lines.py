"""A widget drawn as rows of styled runs, turned into strips once per drawing.

The braille views (the arm, the plots) change a few times a second while the arm moves. Drawn
as one Rich ``Text``, each drawing went through Textual's general text layout (markup, wrapping,
one style lookup per cell) and cost more than everything else on the screen. A
:class:`DrawnLines` widget builds its rows as ``(text, style)`` runs, makes them into strips in
the widget's colours once, and hands the compositor those strips (Textual's line API) until it
is drawn again.
"""

from __future__ import annotations

from typing import Any

from rich.segment import Segment
from rich.style import Style
from textual.geometry import Region, Size
from textual.strip import Strip
from textual.widget import Widget

Run = tuple[str, "Style | None"]


class DrawnLines(Widget):
    """Subclasses return their rows from :meth:`draw` (``width`` x ``height`` cells); a
    repaint (``refresh()``, a reactive attribute that repaints) or a new size draws again."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._strips: list[Strip] | None = None
        self._drawn_size = Size(0, 0)

    def draw(self, width: int, height: int) -> list[list[Run]]:
        """The rows to show, each a list of runs (shorter rows are padded)."""
        raise NotImplementedError

    def redraw(self) -> None:
        """Draw again now and hand the compositor only the rows that look different (the arm
        moves over a floor that stays; a full repaint took every row through Textual's line
        pipeline); before the first drawing, or at a new size, the whole widget."""
        size = self.size
        old = self._strips
        if old is None or size != self._drawn_size or not self.is_mounted:
            self.refresh()
            return
        self._strips = new = self._make_strips(size)
        gutter = self.styles.gutter
        for y, (before, now) in enumerate(zip(old, new)):
            if before != now:
                Widget.refresh(self, Region(gutter.left, gutter.top + y, size.width, 1))

    def _make_strips(self, size: Size) -> list[Strip]:
        base = self.rich_style
        return [Strip([Segment(text, base + style if style is not None else base) for text, style in runs])
                .crop_extend(0, size.width, base) for runs in self.draw(size.width, size.height)]

    def refresh(self, *regions: Any, repaint: bool = True, layout: bool = False, recompose: bool = False) -> "DrawnLines":
        if repaint:
            self._strips = None   # what is shown changed: draw again
        return super().refresh(*regions, repaint=repaint, layout=layout, recompose=recompose)

    def notify_style_update(self) -> None:
        super().notify_style_update()
        self._strips = None   # new colours (a theme, a class): the strips carry the old ones

    def render_line(self, y: int) -> Strip:
        size = self.size
        if self._strips is None or size != self._drawn_size:
            self._drawn_size = size
            self._strips = self._make_strips(size)
        if y < len(self._strips):
            return self._strips[y]
        return Strip.blank(size.width, self.rich_style)
