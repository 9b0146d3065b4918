"""Type, unit and constant checks of expressions: a mixin of the checker.

Expressions have one of two types, numbers and conditions (ON/OFF, DI[n], comparisons); a
quantity is a number with the unit written after it. The mixin reports through the checker's
``at`` and reads its declared variables (``vars``) and point table (``p.points``).
"""

from __future__ import annotations

import numpy as np

from controller.language import nodes as n
from controller.language.units import ALL_UNITS, DIMENSION_UNIT, DIMENSION_WORD, UNITS

N_IO = 16
NUM, BOOL = "number", "condition"


class ValueChecker:
    def quantity(self, q: n.Quantity, dim: str, what: str) -> float | None:
        """Check ``q`` is a number in ``dim``; its constant value in the written unit, or None."""
        inner = _units_inside(q.expr)
        if inner:
            if any(u in ALL_UNITS for u in inner):
                self.at(q, f"write the unit once, after the whole value, as in "
                           f"{what}{'' if what.endswith('=') else ' '}(2*50){DIMENSION_UNIT[dim]}")
            return None
        kind = self.expr(q.expr)
        if kind == BOOL:
            self.at(q, f"{what} needs {DIMENSION_WORD[dim]}, not a condition")
            return None
        value = self.const(q.expr)
        unit = DIMENSION_UNIT[dim]
        if q.unit is None:
            shown = f"{value:g}" if value is not None else "(...)"
            sep = "" if what.endswith("=") else " "
            self.at(q, f"{what} needs a unit: write {what}{sep}{shown}{unit}")
            return None
        if q.unit not in ALL_UNITS:
            return None     # an unknown unit: the lexer has reported it
        if q.unit not in UNITS or UNITS[q.unit][0] != dim:
            accepted = " or ".join(u for u, (d, _) in UNITS.items() if d == dim)
            self.at(q, f"{what} takes {DIMENSION_WORD[dim]} in {accepted}, not {q.unit}")
            return None
        if value is None:
            return None
        return value * UNITS[q.unit][1] / UNITS[unit][1]

    def expect(self, e: n.Expr, kind: str, what: str) -> None:
        self._want(e, self.expr(e), kind, what)

    def _want(self, e: n.Expr, got: str | None, kind: str, what: str) -> None:
        if got is not None and got != kind:
            self.at(e, f"expected {what}, found a {got}")

    def io_index(self, e: n.Expr, kind: str) -> None:
        self.expect(e, NUM, f"a {kind} number 1..{N_IO}")
        c = self.const(e)
        if c is not None and (c != int(c) or not 1 <= c <= N_IO):
            self.at(e, f"{kind}[{c:g}] does not exist: the cell has {kind}[1] to {kind}[{N_IO}]")

    def expr(self, e: n.Expr) -> str | None:
        """Check an expression; its type (NUM or BOOL), or None when an error was reported."""
        if isinstance(e, n.Number):
            if e.unit is not None and e.unit in ALL_UNITS:
                self.at(e, f"a unit belongs after the whole value, once: write (...){e.unit}, "
                           f"as in V=(2*50)mm/s")
                return None
            return NUM
        if isinstance(e, n.Bool):
            return BOOL
        if isinstance(e, n.Name):
            if e.name == "TIMEDOUT":
                return BOOL
            if e.name in self.vars:
                return NUM
            if (e.line, e.name) in self._reported:
                return None
            self._reported.add((e.line, e.name))
            if e.name in self.p.points:
                self.at(e, f"{e.text} is a point, not a number")
            else:
                self.at(e, f"undefined variable '{e.text}': declare it first with VAR {e.text} = 0")
            return None
        if isinstance(e, n.Input):
            self.io_index(e.index, "DI")
            return BOOL
        if isinstance(e, n.Unary):
            want = NUM if e.op == "-" else BOOL
            self.expect(e.operand, want, "a number" if want == NUM else "a condition")
            return want
        if isinstance(e, n.Function):
            for a in e.args:
                self.expect(a, NUM, f"a number in {e.name}(...)")
            return NUM
        if isinstance(e, n.Binary):
            # A chain (1 + 2 + 3 ...) grows to the left as deep as it is long: walk down its
            # left operands in a loop and back up, so that no chain exhausts the stack (the
            # parser limits the nesting of everything else).
            chain = _left_chain(e, BINARY_OPS)
            kind = self.expr(chain[-1].left)
            for b in reversed(chain):
                kind = self._binary(b, kind)
            return kind
        return None

    def _binary(self, e: n.Binary, left: str | None) -> str | None:
        """The type of ``e`` whose left operand has type ``left`` (already checked)."""
        if e.op in ("AND", "OR"):
            self._want(e.left, left, BOOL, f"a condition before {e.op}")
            self.expect(e.right, BOOL, f"a condition after {e.op}")
            return BOOL
        right = self.expr(e.right)
        if e.op in ("=", "<>"):
            if left is not None and right is not None and left != right:
                self.at(e, f"'{e.op}' compares a {left} with a {right}")
            return BOOL
        for side, kind in ((e.left, left), (e.right, right)):
            if kind == BOOL:
                self.at(side, f"'{e.op}' needs numbers, found a condition")
        return BOOL if e.op in ("<", ">", "<=", ">=") else NUM

    def const(self, e: n.Expr) -> float | None:
        """The value of a constant numeric expression, or None."""
        if isinstance(e, n.Number):
            return e.value
        if isinstance(e, n.Unary) and e.op == "-":
            v = self.const(e.operand)
            return -v if v is not None else None
        if isinstance(e, n.Binary) and e.op in ARITHMETIC:
            chain = _left_chain(e, ARITHMETIC)
            a = self.const(chain[-1].left)
            for b in reversed(chain):
                c = self.const(b.right) if a is not None else None
                if c is None:
                    return None
                if b.op == "/":
                    if c == 0:
                        return None
                    a = a / c
                else:
                    a = a + c if b.op == "+" else a - c if b.op == "-" else a * c
                if not np.isfinite(a):
                    return None
            return a
        return None


BINARY_OPS = frozenset(("+", "-", "*", "/", "MOD", "=", "<>", "<", ">", "<=", ">=", "AND", "OR"))
ARITHMETIC = frozenset(("+", "-", "*", "/"))


def _left_chain(e: n.Binary, ops: frozenset[str]) -> list[n.Binary]:
    """``e`` and its left operands as long as they are Binary with an operator of ``ops``."""
    chain = [e]
    while isinstance(chain[-1].left, n.Binary) and chain[-1].left.op in ops:
        chain.append(chain[-1].left)
    return chain


def _units_inside(e: n.Expr) -> list[str]:
    """Units written on numbers inside an expression (they belong after the whole value)."""
    units: list[str] = []
    todo = [e]
    while todo:
        e = todo.pop()
        if isinstance(e, n.Number):
            if e.unit is not None:
                units.append(e.unit)
        elif isinstance(e, n.Unary):
            todo.append(e.operand)
        elif isinstance(e, n.Binary):
            todo += (e.right, e.left)
        elif isinstance(e, n.Function):
            todo += reversed(e.args)
    return units
