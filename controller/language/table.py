"""The POINTS table: ``NAME = CART(...) [CONF=...] [JOINT(...)]``, ``TOOL(...)``, ``FRAME(...)``.

A mixin of the parser (:class:`controller.language.parser._Parser`). A point whose line has an
error is still defined (kind "BROKEN"), so its uses do not add "undefined point" errors.
"""

from __future__ import annotations

from controller.language import nodes as n
from controller.language.lexer import NAME, NUMBER, OP, Token
from controller.language.syntax import INSTRUCTIONS, POINT_VALUES, Cursor, LineError


class TableParser:
    def points(self, program: n.Program) -> None:
        while self.i < len(self.lines):
            if self.tokens[self.i]:
                cur = self.cursor()
                program.point_lines.append(self.i + 1)
                try:
                    self.point(cur, program)
                except LineError as fail:
                    self.errors.append(fail.error)
            self.i += 1

    def point(self, cur: Cursor, program: n.Program) -> None:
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

    def numbers(self, cur: Cursor, word: str) -> list[float]:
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
                raise cur.fail(f"expected a number in {word}(...){cur.found()}")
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
