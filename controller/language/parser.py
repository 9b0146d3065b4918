"""Parser: tokens -> :class:`~controller.language.nodes.Program`, collecting every syntax error.

Grammar (one instruction per line; keywords are case-insensitive; ``;`` starts a comment)::

    file      := {comment} ["ROBOT" NAME] "PROGRAM" NAME body "END" ["POINTS" {pointdef}]
    body      := {statement}
    statement := MOVJ|MOVL|MOVC|MOVS target {target} {option}
               | "SET" "DO" "[" expr "]" "=" expr
               | "WAIT" quantity | "WAIT" expr ["TIMEOUT" "=" quantity]
               | "SPEED" quantity | "TOOL" NAME | "FRAME" NAME | "CALL" NAME
               | "LOAD" "(" expr "," expr "," expr "," expr ")"      ; kg, mm, mm, mm
               | "SUPERVISION" "(" expr ["," expr "," expr "," expr "," expr "," expr] ")" ["RETRACT" "=" quantity]   ; %, mm
               | "VAR" NAME "=" expr | NAME "=" expr
               | "IF" expr "THEN" body ["ELSE" body] "ENDIF"
               | "WHILE" expr body "ENDWHILE"
               | "FOR" NAME "=" expr "TO" expr ["STEP" expr] body "ENDFOR"
               | "LOOP" [expr] body "ENDLOOP"
    target    := NAME | "OFFS" "(" NAME "," expr "," expr "," expr ")"
    option    := "FINE" | NAME "=" quantity          ; V= VJ= Z= ACC= MODE=
    quantity  := NUMBER-with-unit | expr [UNIT]      ; 100mm/s  (2*v)mm/s
    pointdef  := NAME "=" {"CART" "(" 6 numbers ")" | "JOINT" "(" 6 numbers ")" | "CONF" "=" NAME}
               | NAME "=" "TOOL" "(" 6 numbers ")" | NAME "=" "FRAME" "(" 6 numbers ")"

Errors never stop the parse: a bad line is reported and skipped, an unclosed block is closed
where the enclosing one ends. :func:`parse_program` returns the program with the errors;
:func:`parse` raises them together as :class:`ProgramErrors`. The limits of
:mod:`~controller.language.limits` (text size, line length, nesting, errors reported) keep the
work linear in the text and the memory bounded.

This module parses the structure (PROGRAM ... END, blocks and their closers, which instruction a
line holds); the instructions of one line are parsed in :mod:`~controller.language.instructions`,
expressions in :mod:`~controller.language.expressions`, the POINTS table in
:mod:`~controller.language.table`.
"""

from __future__ import annotations

import difflib

from controller.errors import ProgramError, ProgramErrors
from controller.language import nodes as n
from controller.language.errorlog import ErrorLog
from controller.language.expressions import ExpressionParser
from controller.language.instructions import SIMPLE_INSTRUCTIONS, InstructionParser
from controller.language.lexer import NAME, split_lines, tokenize_line
from controller.language.limits import MAX_BLOCK_DEPTH, MAX_LINE_CHARS, MAX_TEXT_CHARS
from controller.language.robot_header import RobotHeaderParser
from controller.language.syntax import CLOSERS, INSTRUCTIONS, KEYWORDS, MOTIONS, Cursor, LineError
from controller.language.table import TableParser


class _Parser(ExpressionParser, InstructionParser, TableParser, RobotHeaderParser):
    """Parses one file: the program's structure (blocks, statements' dispatch) here; single
    instructions, expressions and the point table in the mixins."""

    def __init__(self, text: str, file: str):
        self.file = file
        self.text = text
        self.lines = split_lines(text)
        self.errors = ErrorLog()
        self.tokens = [self.tokenize(src, i + 1) for i, src in enumerate(self.lines)]
        self.i = 0          # index of the current line

    def tokenize(self, source: str, line: int) -> list:
        """The tokens of one line; a line over MAX_LINE_CHARS is one error and no tokens."""
        if len(source) > MAX_LINE_CHARS:
            self.errors.append(ProgramError(
                f"line {line} has {len(source)} characters, more than the {MAX_LINE_CHARS} a "
                "line may have: split it (a VAR can hold part of an expression)", self.file,
                line, MAX_LINE_CHARS + 1, source))
            return []
        return tokenize_line(source, line, self.file, self.errors)

    # --- structure -------------------------------------------------------------------

    def error(self, message: str, line: int, column: int = 1) -> None:
        source = self.lines[line - 1] if 1 <= line <= len(self.lines) else ""
        column = max(1, min(column, len(source) + 1))
        self.errors.append(ProgramError(message, self.file, line, column, source))

    def cursor(self) -> Cursor:
        return Cursor(self.tokens[self.i], self.lines[self.i], self.i + 1, self.file)

    def skip_blank(self) -> None:
        while self.i < len(self.lines) and not self.tokens[self.i]:
            self.i += 1

    def first_word(self) -> str | None:
        toks = self.tokens[self.i]
        return toks[0].upper if toks and toks[0].kind == NAME else None

    def parse(self) -> n.Program:
        self.skip_blank()
        robot = self.robot_header()
        name, text, line, column = "", "", 1, 1
        if self.i >= len(self.lines):
            self.error("empty program: write PROGRAM <name>, the instructions, then END", 1)
        elif self.first_word() == "PROGRAM":
            cur = self.cursor()
            cur.next()
            line = cur.line
            try:
                tok = cur.expect_name("the program's name after PROGRAM")
                name, text = tok.upper, tok.text
                cur.finish()
            except LineError as fail:
                self.errors.append(fail.error)
            self.i += 1
        else:
            tok = self.tokens[self.i][0]
            line = self.i + 1
            self.error(f"a program starts with PROGRAM <name>, found '{tok.text}'", line, tok.column)
        body, end = self.block(("END",), None, 0)
        program = n.Program(line, column, name, text, self.file, body, {}, self.text,
                            self.lines, end_line=end or 0, robot=robot)
        if end is None:
            if self.i < len(self.lines) and self.first_word() == "POINTS":
                self.error("POINTS before END: close the program with END before the POINTS "
                           "table", self.i + 1)
            else:
                self.error(f"PROGRAM {text or '?'} has no END: add END after the last instruction", line)
        else:
            self.i += 1
            self.after_end()
        if self.i < len(self.lines) and self.first_word() == "POINTS":
            program.points_line = self.i + 1
            self.keyword_line()
            self.points(program)
        return program

    def after_end(self) -> None:
        while self.i < len(self.lines):
            toks = self.tokens[self.i]
            if toks:
                if self.first_word() == "POINTS":
                    return
                self.error("only comments and the POINTS table may follow END", self.i + 1,
                           toks[0].column)
            self.i += 1

    def block(self, closers: tuple[str, ...], opener: tuple[str, int] | None,
              depth: int, outer: tuple[str, ...] = ()) -> tuple[list[n.Statement], int | None]:
        """Statements up to one of ``closers`` (not consumed); returns them and its line.

        ``outer`` are the closers of the enclosing blocks: meeting one of them means this block
        was left unterminated (its line is then None and the enclosing block takes the closer).
        """
        body: list[n.Statement] = []
        while True:
            self.skip_blank()
            if self.i >= len(self.lines):
                return body, None
            word = self.first_word()
            if word in closers:
                return body, self.i + 1
            if word in ("END", "POINTS") or word in outer:
                return body, None
            if word in CLOSERS or word == "ELSE":
                self.stray_closer(word, opener)
                self.i += 1
                continue
            stmt = self.statement(depth, closers + outer)
            if stmt is not None:
                body.append(stmt)

    def stray_closer(self, word: str, opener: tuple[str, int] | None) -> None:
        want = "IF" if word == "ELSE" else CLOSERS[word]
        msg = f"{word} without a matching {want}"
        if opener is not None:
            kind, line = opener
            msg += f": the {kind} at line {line} is still open (close it with END{kind})"
        self.error(msg, self.i + 1, self.tokens[self.i][0].column)

    def close(self, kind: str, line: int, column: int, end: int | None) -> int:
        """After a block body: consume its closer, or report the block as unterminated."""
        if end is None:
            self.error(f"{kind} without END{kind}: add END{kind} to close the {kind} opened at "
                       f"line {line}", line, column)
            return line
        self.keyword_line()
        return end

    def keyword_line(self) -> None:
        """Take a line that holds its keyword alone (POINTS, ENDIF, ...): anything after it is an error."""
        cur = self.cursor()
        cur.next()
        try:
            cur.finish()
        except LineError as fail:
            self.errors.append(fail.error)
        self.i += 1

    # --- statements --------------------------------------------------------------------

    def statement(self, depth: int, outer: tuple[str, ...]) -> n.Statement | None:
        cur = self.cursor()
        self.i += 1
        try:
            return self.parse_statement(cur, depth, outer)
        except LineError as fail:
            self.errors.append(fail.error)
            return None

    def parse_statement(self, cur: Cursor, depth: int,
                        outer: tuple[str, ...]) -> n.Statement | None:
        tok = cur.peek()
        if tok.kind != NAME:
            raise cur.fail(f"expected an instruction, found '{tok.text}'")
        word = tok.upper
        if word in ("IF", "WHILE", "FOR", "LOOP") and depth >= MAX_BLOCK_DEPTH:
            raise cur.fail(f"blocks nested deeper than {MAX_BLOCK_DEPTH}: move the inner part "
                           "into a program of its own and CALL it")
        if word in MOTIONS:
            return self.move(cur)
        if word in SIMPLE_INSTRUCTIONS:
            stmt = SIMPLE_INSTRUCTIONS[word](self, cur)
            cur.finish()
            return stmt
        if word in ("IF", "WHILE", "FOR", "LOOP"):
            return self.block_statement(cur, word, depth, outer)
        if word in KEYWORDS:
            raise cur.fail(f"{word} cannot start an instruction")
        if cur.is_op("=", 1):
            cur.next()
            cur.next()
            stmt = n.Assign(tok.line, tok.column, word, self.expr(cur), tok.text)
            cur.finish()
            return stmt
        guess = difflib.get_close_matches(word, INSTRUCTIONS, n=1, cutoff=0.6)
        hint = f"did you mean {guess[0]}?" if guess else \
            "expected MOVJ, MOVL, MOVC, MOVS, SET, WAIT, SPEED, TOOL, FRAME, CALL, VAR, IF, " \
            "WHILE, FOR, LOOP or NAME = value"
        raise cur.fail(f"unknown instruction '{tok.text}': {hint}")

    def block_statement(self, cur: Cursor, word: str, depth: int,
                        outer: tuple[str, ...]) -> n.Statement | None:
        tok = cur.next()
        line, col = tok.line, tok.column
        header: n.Statement
        try:
            if word == "IF":
                cond = self.expr(cur)
                cur.expect_word("THEN", "at the end of the IF line")
                cur.finish()
                header = n.If(line, col, cond, [], [])
            elif word == "WHILE":
                cond = self.expr(cur)
                cur.finish()
                header = n.While(line, col, cond, [])
            elif word == "FOR":
                var = cur.expect_name("the loop variable after FOR, as in FOR i = 1 TO 10")
                cur.expect_op("=", "after the loop variable")
                start = self.expr(cur)
                cur.expect_word("TO", "after the start value, as in FOR i = 1 TO 10")
                stop = self.expr(cur)
                step = None
                if cur.is_word("STEP"):
                    cur.next()
                    step = self.expr(cur)
                cur.finish()
                header = n.For(line, col, var.upper, start, stop, step, [], var.text)
            else:
                count = None if cur.at_end() else self.expr(cur)
                cur.finish()
                header = n.Loop(line, col, count, [])
        except LineError as fail:
            # Keep the block structure so that its closer does not look stray.
            self.errors.append(fail.error)
            header = None
        opener = (word, line)
        if word == "IF":
            then, end = self.block(("ELSE", "ENDIF"), opener, depth + 1, outer)
            orelse: list[n.Statement] = []
            else_line = None
            if end is not None and self.first_word() == "ELSE":
                else_line = end
                cur2 = self.cursor()
                cur2.next()
                try:
                    cur2.finish()
                except LineError as fail:
                    self.errors.append(fail.error)
                self.i += 1
                orelse, end = self.block(("ENDIF",), opener, depth + 1, outer)
            end_line = self.close("IF", line, col, end)
            if header is None:
                return None
            header.then, header.orelse, header.else_line = then, orelse, else_line
        else:
            closer = "END" + word
            body, end = self.block((closer,), opener, depth + 1, outer)
            end_line = self.close(word, line, col, end)
            if header is None:
                return None
            header.body = body
        header.end_line = end_line
        return header

def parse_program(text: str, file: str) -> tuple[n.Program, list[ProgramError]]:
    """Parse ``text``; return the program (as much as could be parsed) and the syntax errors in
    line order (at most MAX_ERRORS, then one MoreErrors for the rest)."""
    if len(text) > MAX_TEXT_CHARS:
        program = n.Program(1, 1, "", "", file, [], {}, text, [])
        errors = [ProgramError(f"the program has {len(text)} characters, more than the "
                               f"{MAX_TEXT_CHARS} a program may have: split it into programs "
                               "that CALL each other", file, 1, 1)]
    else:
        parser = _Parser(text, file)
        program = parser.parse()
        errors = parser.errors.report()
    program.syntax_errors = list(errors)
    return program, errors


def parse(text: str, name: str) -> n.Program:
    """Parse a program; raise :class:`ProgramErrors` listing every syntax error."""
    program, errors = parse_program(text, name)
    if errors:
        raise ProgramErrors(errors)
    return program
