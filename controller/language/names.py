"""The one rule for names: programs, points, tools, frames and variables.

A name is a letter or ``_`` followed by letters, digits and ``_`` (ASCII), at most
:data:`~controller.language.limits.MAX_NAME_CHARS` characters, and no keyword of the language
(names are case-insensitive, so neither is ``end`` nor ``Movl``). The pattern is always used
with ``fullmatch``: ``re.match`` with ``$`` lets a trailing newline through (``"P1\\n"``).

- :func:`name_problem` says what is wrong with a name (or None): for the checker, which
  collects errors;
- :func:`check_name` raises it as a :class:`~controller.errors.ProgramError` at ``file:1:1``
  (``message`` holds the text alone): for names that come from outside a program text, as the
  API's program names and the names of taught points. The runtime turns it into the
  ``CommandError`` of the command that named it.
"""

from __future__ import annotations

import re

from controller.errors import ProgramError
from controller.language.limits import MAX_NAME_CHARS
from controller.language.syntax import KEYWORDS

NAME_PATTERN = r"[A-Za-z_][A-Za-z0-9_]*"
NAME_RE = re.compile(NAME_PATTERN)
_SHOWN = 40     # characters of a bad name quoted in a message


def name_problem(text: object, what: str) -> str | None:
    """Why ``text`` cannot name a ``what`` ("program", "point", ...), or None if it can."""
    if not isinstance(text, str):
        return f"a {what} name is text, got {type(text).__name__}"
    shown = repr(text[:_SHOWN]) + ("..." if len(text) > _SHOWN else "")
    if len(text) > MAX_NAME_CHARS:
        return (f"{shown} cannot name a {what}: it has {len(text)} characters, a name at most "
                f"{MAX_NAME_CHARS}")
    if not NAME_RE.fullmatch(text):
        return (f"{shown} cannot name a {what}: use letters, digits and _, starting with a "
                "letter or _ (no spaces, line breaks, dots or folders)")
    if text.upper() in KEYWORDS:
        return f"{shown} cannot name a {what}: {text.upper()} is a keyword of the language"
    return None


def check_name(text: str, what: str, file: str = "<name>") -> str:
    """``text`` if it can name a ``what``; else raise :class:`ProgramError` saying why."""
    problem = name_problem(text, what)
    if problem is not None:
        raise ProgramError(problem, file, 1, 1)
    return text
