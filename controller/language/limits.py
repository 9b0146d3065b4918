"""The size limits of robot programs, in one place (LANGUAGE.md, "Limits", lists them).

Every limit keeps the work of reading, checking and reporting a program linear in the size of
its text and its memory bounded, whatever the text holds; a text beyond a limit gets a clear
:class:`~controller.errors.ProgramError` at the place where the limit is passed, never a crash
or a hang.
"""

from __future__ import annotations

from controller.errors import ERROR_WINDOW as _ERROR_WINDOW

#: Characters of a program's text (about 1 MB of ASCII); a longer text is refused as a whole.
MAX_TEXT_CHARS = 1_000_000
#: Characters of one line (line break excluded); a longer line is reported and not parsed.
MAX_LINE_CHARS = 20_000
#: Errors reported per program: the first ones in line order, then "and N more errors".
MAX_ERRORS = 100
#: Nesting of one expression: parentheses, signs, NOT, function calls, DI[...] and each right
#: operand (``a + b * c`` is 2 deep, ``a * b + c`` 1). A chain (``1 + 2 + 3 + ...``) nests one
#: level however long (it is built and evaluated in a loop): only the line length limits it.
MAX_EXPR_DEPTH = 64
#: Nesting of IF / WHILE / FOR / LOOP blocks.
MAX_BLOCK_DEPTH = 32
#: Characters of a program or point name (and of a variable, tool or frame name).
MAX_NAME_CHARS = 64
#: Characters of the source line an error prints around its caret (the window of a long line):
#: the errors' own constant, listed here with the other limits.
ERROR_WINDOW = _ERROR_WINDOW
