"""A text that changes with the controller's state, redrawn only when what it shows changed.

``Static.update`` asks for a new layout of the whole screen every time, even with the same
text; twenty state events a second on every widget kept a core busy. :class:`LiveText` keeps its
size (set it in CSS), compares what it is given with what it shows, and repaints only itself.
It renders through Rich once per change into strips that it hands to the compositor (Textual's
line API) until the next change: Textual's general text layout per drawing cost more than
the figures it drew.
"""

from __future__ import annotations

from typing import Any, Hashable

from rich.console import RenderableType
from textual.geometry import Size
from textual.strip import Strip
from textual.widget import Widget


class LiveText(Widget):
    """Shows one Rich renderable; :meth:`paint` repaints only if ``key`` (default: the
    renderable's plain text and styles) differs from the last one shown."""

    DEFAULT_CSS = "LiveText { height: 1; }"

    def __init__(self, renderable: RenderableType = "", **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._renderable: RenderableType = renderable
        self._key: Hashable = None
        self._strips: list[Strip] | None = None
        self._drawn_size = Size(0, 0)

    @property
    def content(self) -> RenderableType:
        return self._renderable

    def paint(self, renderable: RenderableType, key: Hashable = None) -> bool:
        """Show ``renderable``; returns whether it changed (and was repainted)."""
        if key is None:
            key = _key_of(renderable)
        if key == self._key:
            return False
        self._key = key
        self._renderable = renderable
        self.refresh()
        return True

    def refresh(self, *regions: Any, repaint: bool = True, layout: bool = False, recompose: bool = False) -> "LiveText":
        if repaint:
            self._strips = None
        return super().refresh(*regions, repaint=repaint, layout=layout, recompose=recompose)

    def notify_style_update(self) -> None:
        super().notify_style_update()
        self._strips = None   # new colours: the strips carry the old ones

    def render(self) -> RenderableType:
        return self._renderable   # what an auto width or height is measured on

    def render_line(self, y: int) -> Strip:
        size = self.size
        if self._strips is None or size != self._drawn_size:
            self._drawn_size = size
            console = self.app.console
            options = console.options.update(width=max(size.width, 1), height=None, highlight=False, markup=False)
            base = self.rich_style
            lines = console.render_lines(self._renderable, options, style=base, pad=True, new_lines=False)
            self._strips = [Strip(line, size.width) for line in lines]
        if y < len(self._strips):
            return self._strips[y]
        return Strip.blank(size.width, self.rich_style)


def _key_of(renderable: RenderableType) -> Hashable:
    from rich.text import Text

    if isinstance(renderable, Text):
        return (renderable.plain, tuple((s.start, s.end, str(s.style)) for s in renderable.spans), str(renderable.style))
    if isinstance(renderable, str):
        return renderable
    return id(renderable)  # unknown kinds: always repaint (callers pass a key)
