"""Lexer: program text -> tokens, one list per line, each token with its line and column.

The language is line-oriented (one instruction per line, as INFORM and KRL), so the lexer
keeps lines apart; the parser recovers from an error by skipping to the next line. Keywords
and names are case-insensitive: tokens keep their text as written and carry ``upper``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from controller.errors import ProgramError
from controller.language.units import ALL_UNITS

# Token kinds
NAME = "NAME"
NUMBER = "NUMBER"
UNIT = "UNIT"      # a unit right after ')' as in (2*v)mm/s
OP = "OP"

_UNIT_RE = "|".join(re.escape(u) for u in ALL_UNITS)
_TOKEN_RE = re.compile(
    r"(?P<ws>[ \t\f\v]+)"
    r"|(?P<comment>;.*)"
    r"|(?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<op><>|<=|>=|[=<>+\-*/()\[\],])"
)
_UNIT_AFTER = re.compile(rf"(?:{_UNIT_RE})(?![A-Za-z0-9_])")
_NAME_TAIL = re.compile(r"[A-Za-z_][A-Za-z0-9_/%]*")


@dataclass(frozen=True, slots=True)
class Token:
    """One token: ``kind`` (NAME, NUMBER, UNIT, OP), its text, 1-based line and column.

    A NUMBER written with a unit (``100mm/s``) has ``unit`` set and ``text`` covering both.
    """

    kind: str
    text: str
    line: int
    column: int
    value: float = 0.0
    unit: str | None = None

    @property
    def upper(self) -> str:
        return self.text.upper()

    @property
    def end_column(self) -> int:
        return self.column + len(self.text)


_BREAK = re.compile(r"\r\n|\r|\n")


def split_lines(text: str) -> list[str]:
    """The lines of ``text`` without their line breaks.

    Only ``\\n``, ``\\r\\n`` and ``\\r`` break lines (as in every editor), not the other
    characters ``str.splitlines`` knows, so line numbers agree with what people see.
    """
    if not text:
        return []
    lines = _BREAK.split(text)
    if lines[-1] == "":
        lines.pop()
    return lines


def split_lines_keepends(text: str) -> list[str]:
    """Like :func:`split_lines`, each line with its line break (the last may have none)."""
    if not text:
        return []
    out, start = [], 0
    for m in _BREAK.finditer(text):
        out.append(text[start:m.end()])
        start = m.end()
    if start < len(text):
        out.append(text[start:])
    return out


def tokenize_line(source: str, line_no: int, file: str,
                  errors: list[ProgramError]) -> list[Token]:
    """Tokens of one line; problems are appended to ``errors`` and the bad text skipped."""
    tokens: list[Token] = []
    pos = 0
    n = len(source)
    while pos < n:
        m = _TOKEN_RE.match(source, pos)
        col = pos + 1
        if m is None and source[pos] == "%":
            errors.append(ProgramError("'%' must follow a number with no space, as in VJ=20%",
                                       file, line_no, col, source))
            pos += 1
            continue
        if m is None and source[pos] in "#/" and source.startswith(("#", "//"), pos):
            errors.append(ProgramError(f"unexpected '{source[pos]}': comments start with ';'",
                                       file, line_no, col, source))
            break
        if m is None:
            ch = source[pos]
            shown = repr(ch) if ch.isprintable() else f"U+{ord(ch):04X}"
            errors.append(ProgramError(
                f"unexpected character {shown}: only letters, digits, operators and ';' comments "
                f"belong in a program", file, line_no, col, source))
            pos += 1
            continue
        kind = m.lastgroup
        text = m.group()
        pos = m.end()
        if kind in ("ws", "comment"):
            continue
        if kind == "number":
            value = float(text)
            if not math.isfinite(value):
                errors.append(ProgramError(f"number {text} is too large", file, line_no, col,
                                           source))
                value = 0.0
            unit_m = _UNIT_AFTER.match(source, pos)
            if unit_m:
                unit = unit_m.group()
                pos = unit_m.end()
                tokens.append(Token(NUMBER, text + unit, line_no, col, value, unit))
                continue
            tail = _NAME_TAIL.match(source, pos)
            if tail:
                errors.append(ProgramError(
                    f"unknown unit '{tail.group()}' after {text}: units are mm/s, mm, %, s and ms",
                    file, line_no, pos + 1, source))
                pos = tail.end()
                # Keep the unknown unit on the token: the checker stays silent about it.
                tokens.append(Token(NUMBER, text + tail.group(), line_no, col, value,
                                    tail.group()))
                continue
            tokens.append(Token(NUMBER, text, line_no, col, value))
        elif kind == "name":
            tokens.append(Token(NAME, text, line_no, col))
        else:
            if text == ")":
                tokens.append(Token(OP, text, line_no, col))
                unit_m = _UNIT_AFTER.match(source, pos)
                if unit_m:
                    tokens.append(Token(UNIT, unit_m.group(), line_no, pos + 1,
                                        unit=unit_m.group()))
                    pos = unit_m.end()
                continue
            tokens.append(Token(OP, text, line_no, col))
    return tokens
