"""Shared pieces of the parser: the keywords, the cursor over one line's tokens, and the
exception that abandons a line with a syntax error (the parser reports it and goes on)."""

from __future__ import annotations

from controller.errors import ProgramError
from controller.language.lexer import NAME, OP, Token

MOTIONS = ("MOVJ", "MOVL", "MOVC", "MOVS")
INSTRUCTIONS = MOTIONS + ("SET", "WAIT", "SPEED", "TOOL", "LOAD", "SUPERVISION", "FRAME", "CALL", "VAR", "IF", "ELSE",
                          "ENDIF", "WHILE", "ENDWHILE", "FOR", "ENDFOR", "LOOP", "ENDLOOP", "END")
FUNCTIONS = {"ABS": 1, "SQRT": 1, "SIN": 1, "COS": 1, "ROUND": 1, "MIN": 2, "MAX": 2}
KEYWORDS = frozenset(INSTRUCTIONS + tuple(FUNCTIONS) + (
    "PROGRAM", "POINTS", "THEN", "TO", "STEP", "AND", "OR", "NOT", "MOD", "ON", "OFF", "TRUE",
    "FALSE", "DI", "DO", "TIMEOUT", "TIMEDOUT", "OFFS", "CART", "JOINT", "CONF", "FINE"))
CLOSERS = {"ENDIF": "IF", "ENDWHILE": "WHILE", "ENDFOR": "FOR", "ENDLOOP": "LOOP"}
COMPARE = 3
PRECEDENCE = {"OR": 1, "AND": 2, "=": COMPARE, "<>": COMPARE, "<": COMPARE, ">": COMPARE,
              "<=": COMPARE, ">=": COMPARE, "+": 4, "-": 4, "*": 5, "/": 5, "MOD": 5}
POINT_VALUES = {"CART": "x, y, z, rx, ry, rz in mm and degrees",
                "JOINT": "J1..J6 in degrees",
                "TOOL": "x, y, z, rx, ry, rz of the TCP on the flange, mm and degrees",
                "FRAME": "x, y, z, rx, ry, rz of the frame in the world, mm and degrees"}


class LineError(Exception):
    """A syntax error in the current line: stop parsing the line."""

    def __init__(self, error: ProgramError):
        self.error = error


class Cursor:
    """The tokens of one line, consumed left to right."""

    def __init__(self, tokens: list[Token], source: str, line: int, file: str):
        self.tokens = tokens
        self.source = source
        self.line = line
        self.file = file
        self.pos = 0

    def peek(self, ahead: int = 0) -> Token | None:
        i = self.pos + ahead
        return self.tokens[i] if i < len(self.tokens) else None

    def next(self) -> Token:
        tok = self.peek()
        if tok is None:
            raise self.fail("unexpected end of line", self.end_column())
        self.pos += 1
        return tok

    def at_end(self) -> bool:
        return self.pos >= len(self.tokens)

    def is_op(self, text: str, ahead: int = 0) -> bool:
        i = self.pos + ahead
        if i >= len(self.tokens):
            return False
        tok = self.tokens[i]
        return tok.kind == OP and tok.text == text

    def is_word(self, word: str, ahead: int = 0) -> bool:
        tok = self.peek(ahead)
        return tok is not None and tok.kind == NAME and tok.upper == word

    def end_column(self) -> int:
        return self.tokens[-1].end_column if self.tokens else 1

    def fail(self, message: str, column: int | None = None) -> LineError:
        if column is None:
            tok = self.peek()
            column = tok.column if tok is not None else self.end_column()
        column = max(1, min(column, len(self.source) + 1))
        return LineError(ProgramError(message, self.file, self.line, column, self.source))

    def expect_op(self, text: str, what: str) -> Token:
        if not self.is_op(text):
            raise self.fail(f"expected '{text}' {what}{self.found()}")
        return self.next()

    def expect_word(self, word: str, what: str) -> Token:
        if not self.is_word(word):
            raise self.fail(f"expected {word} {what}{self.found()}")
        return self.next()

    def expect_name(self, what: str) -> Token:
        tok = self.peek()
        if tok is None or tok.kind != NAME:
            raise self.fail(f"expected {what}{self.found()}")
        if tok.upper in KEYWORDS:
            raise self.fail(f"expected {what}, found the keyword {tok.upper}")
        return self.next()

    def found(self) -> str:
        """", found ..." naming the next token (or the end of the line), for messages."""
        tok = self.peek()
        return ", found the end of the line" if tok is None else f", found '{tok.text}'"

    def finish(self) -> None:
        tok = self.peek()
        if tok is not None:
            raise self.fail(f"unexpected '{tok.text}' after the end of the instruction")
