"""The robot-program editor: a TextArea with the language's highlighting, line numbers, and
the checker's errors marked at their lines; and a read-only listing that marks the running line.

Highlighting is a small regex lexer (no tree-sitter grammar exists for the robot language); it
only colours, the controller's checker is the one judge of what is valid.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Iterable

from rich.style import Style
from textual.binding import Binding
from textual.widgets import TextArea
from textual.widgets.text_area import TextAreaTheme

KEYWORDS = (
    "PROGRAM END POINTS MOVJ MOVL MOVC MOVS WAIT SET LOOP ENDLOOP FOR TO STEP ENDFOR NEXT IF THEN "
    "ELSE ELSEIF ENDIF WHILE ENDWHILE CALL LABEL GOTO JUMP RETURN STOP PAUSE TOOL BASE ON OFF"
).split()
_TOKENS = re.compile(
    r"(?P<comment>[;#].*$)"
    r"|(?P<string>\"[^\"]*\"?)"
    r"|(?P<function>\b(?:CART|JOINT|CARTESIAN)\b)"
    r"|(?P<keyword>\b(?:" + "|".join(KEYWORDS) + r")\b)"
    r"|(?P<param>\b(?:FINE|V|VJ|VR|Z|A|ACC|DEC|T|TIMEOUT|CONTROL)\b(?==?))"
    r"|(?P<io>\b(?:DO|DI|AO|AI)\b(?=\s*\[))"
    r"|(?P<number>[-+]?\b\d+(?:\.\d*)?(?:e[-+]?\d+)?(?:mm/s|deg/s|mm|deg|ms|s|%)?)"
    r"|(?P<point>\b[A-Za-z_]\w*\b)",
    re.IGNORECASE,
)
TOKEN_STYLE = {
    "comment": "comment",
    "string": "string",
    "function": "function",
    "keyword": "keyword",
    "param": "type",
    "io": "type.builtin",
    "number": "number",
    "point": "variable",
}

PENDANT_THEME = TextAreaTheme(
    name="pendant",
    base_style=Style(color="#e0e0e0", bgcolor="#1b1d23"),
    gutter_style=Style(color="#6b7080", bgcolor="#1b1d23"),
    cursor_style=Style(color="#1b1d23", bgcolor="#f0f0f0"),
    cursor_line_style=Style(bgcolor="#2a2d36"),
    cursor_line_gutter_style=Style(color="#d0d0d0", bgcolor="#2a2d36"),
    selection_style=Style(bgcolor="#44475a"),
    syntax_styles={
        "comment": Style(color="#7f8a99", italic=True),
        "string": Style(color="#e6db74"),
        "function": Style(color="#a6e22e"),
        "keyword": Style(color="#f92672", bold=True),
        "type": Style(color="#66d9ef"),
        "type.builtin": Style(color="#fd971f"),
        "number": Style(color="#ae81ff"),
        "variable": Style(color="#e0e0e0"),
        "error": Style(color="white", bgcolor="#b00020", bold=True, underline=True),
        "error.line": Style(bgcolor="#4a1418"),
        "current.line": Style(bgcolor="#1f5f2f", bold=True),
    },
)


@dataclass(frozen=True)
class CheckError:
    """One error of the controller's checker (1-based line and column)."""

    line: int
    column: int
    message: str
    source_line: str = ""
    #: column of the error in ``source_line`` (the controller sends a long line's window only)
    source_column: int = 0

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "CheckError":
        column = int(d.get("column", 1) or 1)
        return cls(int(d.get("line", 1) or 1), column, str(d.get("message", "")),
                   str(d.get("source_line", "") or ""), int(d.get("caret", column) or column))

    def caret(self) -> str:
        """``file:line:column: message`` then the line (its window) and a caret under the column."""
        pad = " " * max(0, (self.source_column or self.column) - 1)
        return f"{self.line}:{self.column}: {self.message}\n    {self.source_line}\n    {pad}^"


def _byte_offsets(line: str) -> list[int]:
    """Byte offset of each character (and of the end) in the UTF-8 encoding of ``line``."""
    offsets = [0]
    for ch in line:
        offsets.append(offsets[-1] + len(ch.encode("utf-8")))
    return offsets


def lex_line(line: str) -> Iterable[tuple[int, int, str]]:
    """(start char, end char, highlight name) for each token of one program line."""
    for m in _TOKENS.finditer(line):
        kind = m.lastgroup
        if kind:
            yield m.start(), m.end(), TOKEN_STYLE[kind]


class ProgramTextArea(TextArea):
    """TextArea with the robot language's colours and line markers (errors, current line).

    Keys: F1-F8 stay the pendant's screen keys inside the editor too (TextArea's own F6 select
    line / F7 select all would clash); Ctrl+A selects all instead (Home goes to the line start,
    Home then Shift+End selects a line). The help screen (F1) says so.
    """

    BINDINGS = [Binding("ctrl+a", "select_all", "Select all", show=False)]

    def __init__(self, text: str = "", *, read_only: bool = False, soft_wrap: bool = True, **kwargs: Any) -> None:
        # soft wrap: a long line wraps in place instead of scrolling every line sideways
        super().__init__(text, read_only=read_only, show_line_numbers=True, soft_wrap=soft_wrap, tab_behavior="indent", **kwargs)
        self._errors: list[CheckError] = []
        self._current_line: int | None = None  # 1-based
        self.register_theme(PENDANT_THEME)
        self.theme = "pendant"

    @property
    def errors(self) -> list[CheckError]:
        return list(self._errors)

    def set_errors(self, errors: list[CheckError]) -> None:
        self._errors = list(errors)
        self._build_highlight_map()
        self.refresh()

    def set_current_line(self, line: int | None) -> None:
        """Mark ``line`` (1-based; None: none) as the one running; only the rows of the line
        marked before and the new one are drawn again (the whole listing was, every time the
        program moved on a line)."""
        if line == self._current_line:
            return
        before, self._current_line = self._current_line, line
        self._build_highlight_map()
        for changed in (before, line):
            if changed is not None and 1 <= changed <= self.document.line_count:
                wrapped = self.wrapped_document
                top = wrapped.location_to_offset((changed - 1, 0)).y
                self.refresh_lines(top, len(wrapped.get_offsets(changed - 1)) + 1)

    def _build_highlight_map(self) -> None:
        self._line_cache.clear()
        highlights = self._highlights
        highlights.clear()
        errors = getattr(self, "_errors", [])
        current = getattr(self, "_current_line", None)
        for row, line in enumerate(self.document.lines):
            offsets = _byte_offsets(line) if not line.isascii() else None
            if current is not None and row == current - 1:
                highlights[row].append((0, None, "current.line"))
            for start, end, name in lex_line(line):
                if offsets is not None:
                    start, end = offsets[start], offsets[end]
                highlights[row].append((start, end, name))
        for err in errors:
            row = err.line - 1
            if 0 <= row < self.document.line_count:
                line = self.document.lines[row]
                col = min(max(err.column - 1, 0), len(line))
                m = re.compile(r"\S+").match(line, col)
                end = m.end() if m else min(col + 1, len(line))
                highlights[row].insert(0, (0, None, "error.line"))
                offsets = _byte_offsets(line)
                highlights[row].append((offsets[col], offsets[max(end, col)] if end > col else None, "error"))
