"""The instructions of one line: motions with their targets and options, SET, WAIT, SPEED,
LOAD, SUPERVISION, TOOL, FRAME, CALL and VAR.

A mixin of the parser (:class:`controller.language.parser._Parser`): each method takes the
line's :class:`~controller.language.syntax.Cursor` at the instruction's keyword and returns its
node, raising :class:`~controller.language.syntax.LineError` with the column and a hint on the
first mistake. Kept apart from the parser's structure (blocks, closers), which decides which
line holds which instruction and dispatches through :data:`SIMPLE_INSTRUCTIONS`.
"""

from __future__ import annotations

from controller.language import nodes as n
from controller.language.lexer import NAME, UNIT
from controller.language.syntax import KEYWORDS, Cursor


class InstructionParser:
    """Parsers of single instructions (see the module docstring)."""

    def move(self, cur: Cursor) -> n.Move:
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

    def target(self, cur: Cursor) -> n.Target:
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

    def quantity(self, cur: Cursor) -> n.Quantity:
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

    def set_output(self, cur: Cursor) -> n.SetOutput:
        tok = cur.next()
        cur.expect_word("DO", "after SET, as in SET DO[1]=ON")
        cur.expect_op("[", "after DO, as in SET DO[1]=ON")
        index = self.expr(cur)
        cur.expect_op("]", "to close DO[...]")
        cur.expect_op("=", "after DO[...], as in SET DO[1]=ON")
        return n.SetOutput(tok.line, tok.column, index, self.expr(cur))

    def wait(self, cur: Cursor) -> n.Statement:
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

    def speed(self, cur: Cursor) -> n.Speed:
        tok = cur.next()
        if cur.at_end():
            raise cur.fail("SPEED needs a percentage, as in SPEED 50%")
        return n.Speed(tok.line, tok.column, self.quantity(cur))

    def load(self, cur: Cursor) -> n.Load:
        tok = cur.next()
        usage = "as in LOAD(4, 0, 0, 60): mass in kg, centre of gravity x, y, z in mm on the flange"
        cur.expect_op("(", f"after LOAD, {usage}")
        values = [self.expr(cur)]
        for _ in range(3):
            cur.expect_op(",", f"between LOAD's four values, {usage}")
            values.append(self.expr(cur))
        cur.expect_op(")", f"after LOAD's four values, {usage}")
        return n.Load(tok.line, tok.column, values[0], values[1:])

    def supervision(self, cur: Cursor) -> n.Supervision:
        tok = cur.next()
        usage = ("as in SUPERVISION(50) for every axis or SUPERVISION(100, 100, 80, 150, 150, 150) "
                 "per axis: collision sensitivity in %, 100 the default, lower more sensitive, 0 off")
        cur.expect_op("(", f"after SUPERVISION, {usage}")
        values = [self.expr(cur)]
        while cur.is_op(",") and len(values) < 6:
            cur.next()
            values.append(self.expr(cur))
        if len(values) not in (1, 6):
            raise cur.fail(f"SUPERVISION takes one value or six, got {len(values)}: {usage}")
        cur.expect_op(")", f"after SUPERVISION's values, {usage}")
        retract = None
        if cur.is_word("RETRACT"):      # (not a keyword: RETRACT still names a point elsewhere)
            cur.next()
            cur.expect_op("=", "after RETRACT, as in SUPERVISION(100) RETRACT=5mm (back along the path "
                               "after a collision stop; 0mm off)")
            retract = self.quantity(cur)
        return n.Supervision(tok.line, tok.column, values, retract)

    def select(self, cur: Cursor) -> n.Statement:
        tok = cur.next()
        what = "tool" if tok.upper == "TOOL" else "frame"
        name = cur.next() if cur.peek() is not None and cur.peek().kind == NAME else None
        if name is None:
            raise cur.fail(f"{tok.upper} needs the name of a {what} from the POINTS table or "
                           f"the cell's tools.yaml"
                           + (" (or TOOL0)" if what == "tool" else " (or WORLD)"))
        cls = n.SelectTool if what == "tool" else n.SelectFrame
        return cls(name.line, name.column, name.upper, name.text)

    def call(self, cur: Cursor) -> n.Call:
        cur.next()
        name = cur.expect_name("the name of the program to call, as in CALL pick")
        return n.Call(name.line, name.column, name.upper, name.text)

    def var(self, cur: Cursor) -> n.VarDecl:
        cur.next()
        name = cur.expect_name("a variable name after VAR, as in VAR count = 0")
        cur.expect_op("=", "after the variable name: a VAR needs a start value, as in VAR n = 0")
        return n.VarDecl(name.line, name.column, name.upper, self.expr(cur), name.text)


#: The instructions without a block, by keyword (the parser then checks that the line ends)
SIMPLE_INSTRUCTIONS = {
    "SET": InstructionParser.set_output,
    "WAIT": InstructionParser.wait,
    "SPEED": InstructionParser.speed,
    "LOAD": InstructionParser.load,
    "SUPERVISION": InstructionParser.supervision,
    "TOOL": InstructionParser.select,
    "FRAME": InstructionParser.select,
    "CALL": InstructionParser.call,
    "VAR": InstructionParser.var,
}
