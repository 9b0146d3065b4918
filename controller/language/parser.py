"""Parser: tokens -> :class:`~controller.language.nodes.Program`, collecting every syntax error.

Grammar (one instruction per line; keywords are case-insensitive; ``;`` starts a comment)::

    file      := {comment} "PROGRAM" NAME body "END" ["POINTS" {pointdef}]
    body      := {statement}
    statement := MOVJ|MOVL|MOVC|MOVS target {target} {option}
               | "SET" "DO" "[" expr "]" "=" expr
               | "WAIT" quantity | "WAIT" expr ["TIMEOUT" "=" quantity]
               | "SPEED" quantity | "TOOL" NAME | "FRAME" NAME | "CALL" NAME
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
:func:`parse` raises them together as :class:`ProgramErrors`.
"""

from __future__ import annotations

import difflib

from controller.errors import ProgramError, ProgramErrors
from controller.language import nodes as n
from controller.language.lexer import NAME, NUMBER, OP, UNIT, Token, split_lines, tokenize_line

MOTIONS = ("MOVJ", "MOVL", "MOVC", "MOVS")
INSTRUCTIONS = MOTIONS + ("SET", "WAIT", "SPEED", "TOOL", "FRAME", "CALL", "VAR", "IF", "ELSE",
                          "ENDIF", "WHILE", "ENDWHILE", "FOR", "ENDFOR", "LOOP", "ENDLOOP", "END")
FUNCTIONS = {"ABS": 1, "SQRT": 1, "SIN": 1, "COS": 1, "ROUND": 1, "MIN": 2, "MAX": 2}
KEYWORDS = frozenset(INSTRUCTIONS + tuple(FUNCTIONS) + (
    "PROGRAM", "POINTS", "THEN", "TO", "STEP", "AND", "OR", "NOT", "MOD", "ON", "OFF", "TRUE",
    "FALSE", "DI", "DO", "TIMEOUT", "TIMEDOUT", "OFFS", "CART", "JOINT", "CONF", "FINE"))
CLOSERS = {"ENDIF": "IF", "ENDWHILE": "WHILE", "ENDFOR": "FOR", "ENDLOOP": "LOOP"}
MAX_BLOCK_DEPTH = 32
COMPARE = 3
PRECEDENCE = {"OR": 1, "AND": 2, "=": COMPARE, "<>": COMPARE, "<": COMPARE, ">": COMPARE,
              "<=": COMPARE, ">=": COMPARE, "+": 4, "-": 4, "*": 5, "/": 5, "MOD": 5}
MAX_EXPR_DEPTH = 64
POINT_VALUES = {"CART": "x, y, z, rx, ry, rz in mm and degrees",
                "JOINT": "J1..J6 in degrees",
                "TOOL": "x, y, z, rx, ry, rz of the TCP on the flange, mm and degrees",
                "FRAME": "x, y, z, rx, ry, rz of the frame in the world, mm and degrees"}


class _Fail(Exception):
    """A syntax error in the current line: stop parsing the line."""

    def __init__(self, error: ProgramError):
        self.error = error


class _Cursor:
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

    def fail(self, message: str, column: int | None = None) -> _Fail:
        if column is None:
            tok = self.peek()
            column = tok.column if tok is not None else self.end_column()
        column = max(1, min(column, len(self.source) + 1))
        return _Fail(ProgramError(message, self.file, self.line, column, self.source))

    def expect_op(self, text: str, what: str) -> Token:
        if not self.is_op(text):
            raise self.fail(f"expected '{text}' {what}{self._found()}")
        return self.next()

    def expect_word(self, word: str, what: str) -> Token:
        if not self.is_word(word):
            raise self.fail(f"expected {word} {what}{self._found()}")
        return self.next()

    def expect_name(self, what: str) -> Token:
        tok = self.peek()
        if tok is None or tok.kind != NAME:
            raise self.fail(f"expected {what}{self._found()}")
        if tok.upper in KEYWORDS:
            raise self.fail(f"expected {what}, found the keyword {tok.upper}")
        return self.next()

    def _found(self) -> str:
        tok = self.peek()
        return ", found the end of the line" if tok is None else f", found '{tok.text}'"

    def finish(self) -> None:
        tok = self.peek()
        if tok is not None:
            raise self.fail(f"unexpected '{tok.text}' after the end of the instruction")


class _Parser:
    def __init__(self, text: str, file: str):
        self.file = file
        self.text = text
        self.lines = split_lines(text)
        self.errors: list[ProgramError] = []
        self.tokens = [tokenize_line(src, i + 1, file, self.errors)
                       for i, src in enumerate(self.lines)]
        self.i = 0          # index of the current line

    # --- structure -------------------------------------------------------------------

    def error(self, message: str, line: int, column: int = 1) -> None:
        source = self.lines[line - 1] if 1 <= line <= len(self.lines) else ""
        column = max(1, min(column, len(source) + 1))
        self.errors.append(ProgramError(message, self.file, line, column, source))

    def cursor(self) -> _Cursor:
        return _Cursor(self.tokens[self.i], self.lines[self.i], self.i + 1, self.file)

    def skip_blank(self) -> None:
        while self.i < len(self.lines) and not self.tokens[self.i]:
            self.i += 1

    def first_word(self) -> str | None:
        toks = self.tokens[self.i]
        return toks[0].upper if toks and toks[0].kind == NAME else None

    def parse(self) -> n.Program:
        self.skip_blank()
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
            except _Fail as fail:
                self.errors.append(fail.error)
            self.i += 1
        else:
            tok = self.tokens[self.i][0]
            line = self.i + 1
            self.error(f"a program starts with PROGRAM <name>, found '{tok.text}'", line,
                       tok.column)
        body, end = self.block(("END",), None, 0)
        program = n.Program(line, column, name, text, self.file, body, {}, self.text,
                            self.lines, end_line=end or 0)
        if end is None:
            if self.i < len(self.lines) and self.first_word() == "POINTS":
                self.error("POINTS before END: close the program with END before the POINTS "
                           "table", self.i + 1)
            else:
                self.error(f"PROGRAM {text or '?'} has no END: add END after the last "
                           "instruction", line)
        else:
            self.i += 1
            self.after_end()
        if self.i < len(self.lines) and self.first_word() == "POINTS":
            program.points_line = self.i + 1
            cur = self.cursor()
            cur.next()
            try:
                cur.finish()
            except _Fail as fail:
                self.errors.append(fail.error)
            self.i += 1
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
        cur = self.cursor()
        cur.next()
        try:
            cur.finish()
        except _Fail as fail:
            self.errors.append(fail.error)
        self.i += 1
        return end

    # --- statements --------------------------------------------------------------------

    def statement(self, depth: int, outer: tuple[str, ...]) -> n.Statement | None:
        cur = self.cursor()
        self.i += 1
        try:
            return self.parse_statement(cur, depth, outer)
        except _Fail as fail:
            self.errors.append(fail.error)
            return None

    def parse_statement(self, cur: _Cursor, depth: int,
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
        if word in _SIMPLE:
            stmt = _SIMPLE[word](self, cur)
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

    def block_statement(self, cur: _Cursor, word: str, depth: int,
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
        except _Fail as fail:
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
                except _Fail as fail:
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

    def move(self, cur: _Cursor) -> n.Move:
        tok = cur.next()
        targets: list[n.Target] = []
        while True:
            t = cur.peek()
            if t is None or t.kind != NAME or t.upper == "FINE" or cur.is_op("=", 1):
                break
            targets.append(self.target(cur))
        if not targets:
            raise cur.fail(f"{tok.upper} needs a point to move to, as in {tok.upper} P1 "
                           + ("VJ=20%" if tok.upper == "MOVJ" else "V=100mm/s"))
        options: list[n.Option] = []
        while not cur.at_end():
            key = cur.peek()
            if key.kind == NAME and key.upper == "FINE":
                cur.next()
                options.append(n.Option(key.line, key.column, "FINE", None))
                continue
            if key.kind != NAME or not cur.is_op("=", 1):
                raise cur.fail(f"expected an option such as V=100mm/s, Z=5mm or FINE, found "
                               f"'{key.text}'")
            cur.next()
            cur.next()
            options.append(n.Option(key.line, key.column, key.upper, self.quantity(cur)))
        return n.Move(tok.line, tok.column, tok.upper, targets, options, tok.text)

    def target(self, cur: _Cursor) -> n.Target:
        tok = cur.next()
        if tok.upper == "OFFS" and cur.is_op("("):
            cur.next()
            ptok = cur.expect_name("a point name in OFFS(P, dx, dy, dz)")
            point = n.PointRef(ptok.line, ptok.column, ptok.upper, ptok.text)
            deltas = []
            for _ in range(3):
                cur.expect_op(",", "in OFFS(P, dx, dy, dz): it takes a point and three offsets "
                              "in mm")
                deltas.append(self.expr(cur))
            cur.expect_op(")", "to close OFFS(P, dx, dy, dz)")
            return n.Offset(tok.line, tok.column, point, *deltas)
        if tok.upper in KEYWORDS:
            raise cur.fail(f"expected a point name, found the keyword {tok.upper}", tok.column)
        return n.PointRef(tok.line, tok.column, tok.upper, tok.text)

    def quantity(self, cur: _Cursor) -> n.Quantity:
        first = cur.peek()
        if first is None:
            raise cur.fail("expected a value, found the end of the line")
        expr = self.expr(cur)
        if isinstance(expr, n.Number) and expr.unit is not None:
            return n.Quantity(expr.line, expr.column, n.Number(expr.line, expr.column,
                                                                 expr.value), expr.unit)
        tok = cur.peek()
        if tok is not None and tok.kind == UNIT:
            cur.next()
            return n.Quantity(first.line, first.column, expr, tok.unit)
        return n.Quantity(first.line, first.column, expr, None)

    def set_output(self, cur: _Cursor) -> n.SetOutput:
        tok = cur.next()
        cur.expect_word("DO", "after SET, as in SET DO[1]=ON")
        cur.expect_op("[", "after DO, as in SET DO[1]=ON")
        index = self.expr(cur)
        cur.expect_op("]", "to close DO[...]")
        cur.expect_op("=", "after DO[...], as in SET DO[1]=ON")
        return n.SetOutput(tok.line, tok.column, index, self.expr(cur))

    def wait(self, cur: _Cursor) -> n.Statement:
        tok = cur.next()
        if cur.at_end():
            raise cur.fail("WAIT needs a time or a condition, as in WAIT 0.5s or "
                           "WAIT DI[1]=ON TIMEOUT=5s")
        start = cur.pos
        first = cur.peek()
        expr = self.expr(cur)
        if isinstance(expr, n.Number) or (not cur.at_end() and cur.peek().kind == UNIT):
            cur.pos = start
            return n.WaitTime(tok.line, tok.column, self.quantity(cur))
        text = cur.source[first.column - 1:(cur.peek(-1) or first).end_column - 1]
        timeout = None
        if cur.is_word("TIMEOUT"):
            cur.next()
            cur.expect_op("=", "after TIMEOUT, as in TIMEOUT=5s")
            timeout = self.quantity(cur)
        return n.WaitUntil(tok.line, tok.column, expr, timeout, text)

    def speed(self, cur: _Cursor) -> n.Speed:
        tok = cur.next()
        if cur.at_end():
            raise cur.fail("SPEED needs a percentage, as in SPEED 50%")
        return n.Speed(tok.line, tok.column, self.quantity(cur))

    def select(self, cur: _Cursor) -> n.Statement:
        tok = cur.next()
        what = "tool" if tok.upper == "TOOL" else "frame"
        name = cur.next() if cur.peek() is not None and cur.peek().kind == NAME else None
        if name is None:
            raise cur.fail(f"{tok.upper} needs the name of a {what} from the POINTS table"
                           + (" (or TOOL0)" if what == "tool" else " (or WORLD)"))
        cls = n.SelectTool if what == "tool" else n.SelectFrame
        return cls(name.line, name.column, name.upper, name.text)

    def call(self, cur: _Cursor) -> n.Call:
        cur.next()
        name = cur.expect_name("the name of the program to call, as in CALL pick")
        return n.Call(name.line, name.column, name.upper, name.text)

    def var(self, cur: _Cursor) -> n.VarDecl:
        cur.next()
        name = cur.expect_name("a variable name after VAR, as in VAR count = 0")
        cur.expect_op("=", "after the variable name: a VAR needs a start value, as in VAR n = 0")
        return n.VarDecl(name.line, name.column, name.upper, self.expr(cur), name.text)

    # --- expressions ---------------------------------------------------------------------

    def expr(self, cur: _Cursor, depth: int = 0) -> n.Expr:
        return self.climb(cur, 1, depth)

    def climb(self, cur: _Cursor, min_prec: int, depth: int) -> n.Expr:
        """Precedence climbing over :data:`PRECEDENCE`; ``depth`` counts nesting (parentheses,
        signs, NOT, function calls), which is limited so that no input exhausts the stack."""
        if depth > MAX_EXPR_DEPTH:
            raise cur.fail(f"expression nested deeper than {MAX_EXPR_DEPTH} levels: split it "
                           "with a VAR")
        left = self.unary(cur, depth)
        tokens = cur.tokens
        while cur.pos < len(tokens):
            tok = tokens[cur.pos]
            prec = PRECEDENCE.get(tok.upper) if tok.kind != NUMBER else None
            if prec is None or prec < min_prec:
                return left
            cur.pos += 1
            right = self.climb(cur, prec + 1, depth)
            left = n.Binary(tok.line, tok.column, tok.upper, left, right)
            if prec == COMPARE and cur.pos < len(tokens) and \
                    PRECEDENCE.get(tokens[cur.pos].upper) == COMPARE:
                raise cur.fail("comparisons do not chain: join them with AND")
        return left

    def unary(self, cur: _Cursor, depth: int) -> n.Expr:
        tok = cur.peek()
        if tok is not None and tok.kind != NUMBER and tok.upper in ("-", "NOT"):
            cur.next()
            if depth + 1 > MAX_EXPR_DEPTH:
                raise cur.fail(f"expression nested deeper than {MAX_EXPR_DEPTH} levels: split "
                               "it with a VAR")
            operand = self.unary(cur, depth + 1) if tok.upper == "-" else \
                self.climb(cur, COMPARE, depth + 1)
            return n.Unary(tok.line, tok.column, tok.upper, operand)
        return self.primary(cur, depth)

    def primary(self, cur: _Cursor, depth: int) -> n.Expr:
        tok = cur.peek()
        if tok is None:
            raise cur.fail("expected a value, found the end of the line")
        if tok.kind == NUMBER:
            cur.next()
            return n.Number(tok.line, tok.column, tok.value, tok.unit)
        if tok.kind == OP and tok.text == "(":
            cur.next()
            inner = self.expr(cur, depth + 1)
            cur.expect_op(")", "to close the '('")
            return inner
        if tok.kind != NAME:
            raise cur.fail(f"expected a value, found '{tok.text}'")
        cur.next()
        word = tok.upper
        if word in ("ON", "TRUE", "OFF", "FALSE"):
            return n.Bool(tok.line, tok.column, word in ("ON", "TRUE"))
        if word == "DI":
            cur.expect_op("[", "after DI, as in DI[1]")
            index = self.expr(cur, depth + 1)
            cur.expect_op("]", "to close DI[...]")
            return n.Input(tok.line, tok.column, index)
        if word == "DO":
            raise cur.fail("DO[...] is an output: SET it with SET DO[n]=ON; conditions read "
                           "inputs DI[n]", tok.column)
        if word in FUNCTIONS:
            cur.expect_op("(", f"after {word}, as in {word}(x)")
            args = [self.expr(cur, depth + 1)]
            while cur.is_op(","):
                cur.next()
                args.append(self.expr(cur, depth + 1))
            cur.expect_op(")", f"to close {word}(...)")
            if len(args) != FUNCTIONS[word]:
                raise cur.fail(f"{word} takes {FUNCTIONS[word]} value(s), got {len(args)}",
                               tok.column)
            return n.Function(tok.line, tok.column, word, args)
        if word == "TIMEDOUT":
            return n.Name(tok.line, tok.column, word, tok.text)
        if word in KEYWORDS:
            raise cur.fail(f"expected a value, found the keyword {word}", tok.column)
        return n.Name(tok.line, tok.column, word, tok.text)

    # --- point table -----------------------------------------------------------------------

    def points(self, program: n.Program) -> None:
        while self.i < len(self.lines):
            if self.tokens[self.i]:
                cur = self.cursor()
                program.point_lines.append(self.i + 1)
                try:
                    self.point(cur, program)
                except _Fail as fail:
                    self.errors.append(fail.error)
            self.i += 1

    def point(self, cur: _Cursor, program: n.Program) -> None:
        tok = cur.peek()
        if tok.kind == NAME and tok.upper in INSTRUCTIONS:
            raise cur.fail(f"{tok.upper} in the POINTS table: instructions belong between "
                           "PROGRAM and END")
        name = cur.expect_name("a point name, as in P1 = CART(x, y, z, rx, ry, rz)")
        # From here on the name is defined, even if the rest of the line is wrong.
        pdef = n.PointDef(name.line, name.column, name.upper, name.text, "BROKEN")
        if name.upper in program.points:
            first = program.points[name.upper]
            raise cur.fail(f"point {name.text} is defined twice (first at line {first.line})",
                           name.column)
        program.points[name.upper] = pdef
        cur.expect_op("=", f"after {name.text}, as in {name.text} = CART(x, y, z, rx, ry, rz)")
        kinds: dict[str, Token] = {}
        values: dict[str, list[float]] = {}
        while not cur.at_end():
            item = cur.next()
            word = item.upper if item.kind == NAME else ""
            if word in kinds:
                raise cur.fail(f"{word} is given twice for {name.text}", item.column)
            if word == "CONF":
                cur.expect_op("=", "after CONF, as in CONF=FUN")
                conf = cur.next()
                if conf.kind != NAME:
                    raise cur.fail("CONF= takes a configuration name such as FUN "
                                   "(shoulder F/B, elbow U/D, wrist N/F)", conf.column)
                kinds[word] = conf
                pdef.conf, pdef.conf_pos = conf.upper, (conf.line, conf.column)
                continue
            if word not in POINT_VALUES:
                raise cur.fail(f"expected CART(...), JOINT(...), CONF=, TOOL(...) or FRAME(...) "
                               f"for {name.text}, found '{item.text}'", item.column)
            kinds[word] = item
            values[word] = self.numbers(cur, word)
        if not kinds:
            raise cur.fail(f"{name.text} has no value: write CART(x, y, z, rx, ry, rz) and/or "
                           "JOINT(j1, j2, j3, j4, j5, j6)")
        special = [k for k in kinds if k in ("TOOL", "FRAME")]
        if special and len(kinds) > 1:
            raise cur.fail(f"{special[0]}(...) stands alone: a tool or frame has no "
                           "CART, JOINT or CONF", kinds[special[0]].column)
        if "CONF" in kinds and "CART" not in kinds:
            raise cur.fail("CONF= belongs to a CART(...) value", kinds["CONF"].column)
        pdef.kind = special[0] if special else "POINT"
        if "CART" in values or special:
            key = special[0] if special else "CART"
            pdef.cart, pdef.cart_pos = values[key], (kinds[key].line, kinds[key].column)
        if "JOINT" in values:
            pdef.joint, pdef.joint_pos = values["JOINT"], (kinds["JOINT"].line,
                                                           kinds["JOINT"].column)

    def numbers(self, cur: _Cursor, word: str) -> list[float]:
        """``( n, n, ... )``: six signed plain numbers (the point table's hot loop)."""
        open_tok = cur.expect_op("(", f"after {word}, as in {word}({POINT_VALUES[word]})")
        out: list[float] = []
        tokens = cur.tokens
        count = len(tokens)
        while True:
            sign = 1.0
            tok = tokens[cur.pos] if cur.pos < count else None
            if tok is not None and tok.kind == OP and tok.text in "-+":
                sign = -1.0 if tok.text == "-" else 1.0
                cur.pos += 1
                tok = tokens[cur.pos] if cur.pos < count else None
            if tok is None or tok.kind != NUMBER:
                raise cur.fail(f"expected a number in {word}(...){cur._found()}")
            cur.pos += 1
            if tok.unit is not None:
                raise cur.fail(f"write {word} values without units: they are "
                               f"{POINT_VALUES[word]}", tok.column)
            out.append(sign * tok.value)
            tok = tokens[cur.pos] if cur.pos < count else None
            if tok is not None and tok.kind == OP and tok.text == ")":
                cur.pos += 1
                break
            cur.expect_op(",", f"between the values of {word}(...)")
        if len(out) != 6:
            raise cur.fail(f"{word} needs 6 values ({POINT_VALUES[word]}), got {len(out)}",
                           open_tok.column)
        return out


_SIMPLE = {
    "SET": _Parser.set_output,
    "WAIT": _Parser.wait,
    "SPEED": _Parser.speed,
    "TOOL": _Parser.select,
    "FRAME": _Parser.select,
    "CALL": _Parser.call,
    "VAR": _Parser.var,
}


def parse_program(text: str, file: str) -> tuple[n.Program, list[ProgramError]]:
    """Parse ``text``; return the program (as much as could be parsed) and every syntax error."""
    parser = _Parser(text, file)
    program = parser.parse()
    errors = sorted(parser.errors, key=lambda e: (e.line, e.column))
    program.syntax_errors = list(errors)
    return program, errors


def parse(text: str, name: str) -> n.Program:
    """Parse a program; raise :class:`ProgramErrors` listing every syntax error."""
    program, errors = parse_program(text, name)
    if errors:
        raise ProgramErrors(errors)
    return program
