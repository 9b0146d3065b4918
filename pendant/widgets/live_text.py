"""A text that changes with the controller's state, redrawn only when what it shows changed.

``Static.update`` asks for a new layout of the whole screen every time, even with the same
text; twenty state events a second on every widget kept a core busy. :class:`LiveText` keeps its
size (set it in CSS), compares what it is given with what it shows, and repaints only itself.
"""

from __future__ import annotations

from typing import Any, Hashable

from rich.console import RenderableType
from textual.widget import Widget


class LiveText(Widget):
    """Shows one Rich renderable; :meth:`paint` repaints only if ``key`` (default: the
    renderable's plain text and styles) differs from the last one shown."""

    DEFAULT_CSS = "LiveText { height: 1; }"

    def __init__(self, renderable: RenderableType = "", **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._renderable: RenderableType = renderable
        self._key: Hashable = None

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

    def render(self) -> RenderableType:
        return self._renderable


def _key_of(renderable: RenderableType) -> Hashable:
    from rich.text import Text

    if isinstance(renderable, Text):
        return (renderable.plain, tuple((s.start, s.end, str(s.style)) for s in renderable.spans), str(renderable.style))
    if isinstance(renderable, str):
        return renderable
    return id(renderable)  # unknown kinds: always repaint (callers pass a key)
