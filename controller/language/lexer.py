"""Lexer: program text -> tokens, one list per line, each token with its line and column.

The language is line-oriented (one instruction per line, as INFORM and KRL), so the lexer
keeps lines apart; the parser recovers from an error by skipping to the next line. Keywords
and names are case-insensitive: tokens keep their text as written and carry ``upper``.
"""

from __future__ import annotations

import math
import re
from typing import NamedTuple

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
    rf"(?:(?P<unit>{_UNIT_RE})(?![A-Za-z0-9_])|(?P<tail>[A-Za-z_][A-Za-z0-9_/%]*))?"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    rf"|(?P<rparen>\))(?:(?P<punit>{_UNIT_RE})(?![A-Za-z0-9_]))?"
    r"|(?P<op><>|<=|>=|[=<>+\-*/(\[\],])"
)


class Token(NamedTuple):
    """One token: ``kind`` (NAME, NUMBER, UNIT, OP), its text, 1-based line and column.

    A NUMBER written with a unit (``100mm/s``) has ``unit`` set and ``text`` covering both.
    ``upper`` is the text in upper case (keywords and names are case-insensitive).
    """

    kind: str
    text: str
    line: int
    column: int
    value: float = 0.0
    unit: str | None = None
    upper: str = ""

    @property
    def end_column(self) -> int:
        return self.column + len(self.text)


_BREAK = re.compile(r"\r\n|\r|\n")
_RUN = re.compile(r"(.)\1*", re.DOTALL)     # a character and its repetitions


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
    append = tokens.append
    match = _TOKEN_RE.match
    # A byte-order mark (some editors write one) is no character of the program.
    pos = 1 if line_no == 1 and source.startswith("\ufeff") else 0
    n = len(source)
    while pos < n:
        m = match(source, pos)
        col = pos + 1
        if m is None:
            # A character repeated is one mistake: one error for the run, not one each ('.'
            # alone may start a number further on: ..5 is '.' and .5).
            end = pos + 1 if source[pos] == "." else _RUN.match(source, pos).end()
            if _bad_character(source, pos, end - pos, line_no, file, errors):
                break
            pos = end
            continue
        kind = m.lastgroup
        pos = m.end()
        if kind == "ws" or kind == "comment":
            continue
        if kind == "name":
            text = m.group()
            append(Token(NAME, text, line_no, col, 0.0, None, text.upper()))
        elif kind == "op":
            text = m.group()
            append(Token(OP, text, line_no, col, 0.0, None, text))
        elif kind in ("rparen", "punit"):
            append(Token(OP, ")", line_no, col, 0.0, None, ")"))
            if kind == "punit":
                unit = m.group("punit")
                append(Token(UNIT, unit, line_no, col + 1, 0.0, unit, unit))
        else:
            number = m.group("number")
            value = float(number)
            if not math.isfinite(value):
                errors.append(ProgramError(f"number {number} is too large", file, line_no, col,
                                           source))
                value = 0.0
            unit = m.group("unit")
            if kind == "tail":
                # Keep the unknown unit on the token: the checker stays silent about it.
                unit = m.group("tail")
                known = [u for u in ALL_UNITS if u.lower() == unit.lower()]
                hint = f"write it in lower case: {known[0]}" if known else \
                    "units are mm/s, mm, %, s and ms"
                errors.append(ProgramError(f"unknown unit '{unit}' after {number}: {hint}",
                                           file, line_no, col + len(number), source))
            text = m.group()
            append(Token(NUMBER, text, line_no, col, value, unit, text))
    return tokens


def _bad_character(source: str, pos: int, count: int, line_no: int, file: str,
                   errors: list[ProgramError]) -> bool:
    """Report the character at ``pos`` (repeated ``count`` times from there); True when the
    rest of the line is to be skipped."""
    col = pos + 1
    ch = source[pos]
    if ch == "%":
        errors.append(ProgramError("'%' must follow a number with no space, as in VJ=20%",
                                   file, line_no, col, source))
        return False
    if source.startswith(("#", "//"), pos):
        errors.append(ProgramError(f"unexpected '{ch}': comments start with ';'",
                                   file, line_no, col, source))
        return True
    shown = repr(ch) if ch.isprintable() else f"U+{ord(ch):04X}"
    times = f" ({count} in a row)" if count > 1 else ""
    errors.append(ProgramError(
        f"unexpected character {shown}{times}: only letters, digits, operators and ';' comments "
        f"belong in a program", file, line_no, col, source))
    return False
