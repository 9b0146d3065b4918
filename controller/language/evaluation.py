"""Run-time values: a program's variables on the call stack, and expressions evaluated.

A mixin of the interpreter (:class:`controller.language.interpreter.Interpreter`), as the
checker's :mod:`~controller.language.values` is of the checker: numbers, conditions, DI/DO
indices and WAIT conditions (as truth tables over the inputs they read) computed from a
:class:`CallFrame`'s variables and the inputs of the last :class:`IOState`. Kept apart from
control flow because this is where run-time arithmetic errors arise (division by zero, a
result too large, an I/O index out of range), each reported through the interpreter's
``_error`` at the expression's position. The mixin reads ``_io`` and ``_timed_out``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from controller.language import nodes as n
from controller.language.actions import N_INPUTS, N_OUTPUTS, InputCondition, IOState
from controller.planner.requests import SourceRef


@dataclass
class CallFrame:
    """One program on the call stack: its variables and the instruction it is at."""

    program: n.Program
    vars: dict[str, float] = field(default_factory=dict)
    node: n.Node | None = None

    def source(self) -> SourceRef:
        node = self.node or self.program
        lines = self.program.lines
        text = lines[node.line - 1].split(";")[0].strip() if 1 <= node.line <= len(lines) else ""
        return SourceRef(self.program.file, node.line, node.column, text)


class ExpressionEvaluator:
    """The values of expressions at run time (see the module docstring)."""

    def _num(self, e: n.Expr, frame: CallFrame) -> float:
        return float(self._value(e, frame, self._io))

    def _input_condition(self, cond: n.Expr, frame: CallFrame) -> InputCondition:
        """The WAIT condition ``cond`` as a truth table over the inputs it reads."""
        indices, stack = [], [cond]
        while stack:                      # iterative: a long chain is as deep as it is long
            e = stack.pop()
            if isinstance(e, n.Input):
                i = self._index(e.index, frame, "DI")
                if i not in indices:
                    indices.append(i)
            elif isinstance(e, n.Unary):
                stack.append(e.operand)
            elif isinstance(e, n.Binary):
                stack += [e.left, e.right]
            elif isinstance(e, n.Function):
                stack += list(e.args)
        indices.sort()
        holds = set()
        for bits in range(1 << len(indices)):
            inputs = [False] * N_INPUTS
            for k, i in enumerate(indices):
                inputs[i - 1] = bool(bits >> k & 1)
            if self._value(cond, frame, IOState(tuple(inputs))):
                holds.add(bits)
        return InputCondition(tuple(indices), frozenset(holds))

    def _truth(self, e: n.Expr, frame: CallFrame) -> bool:
        return bool(self._value(e, frame, self._io))

    def _index(self, e: n.Expr, frame: CallFrame, kind: str) -> int:
        value = self._num(e, frame)
        if value != int(value) or not 1 <= value <= N_OUTPUTS:
            raise self._error(f"{kind}[{value:g}] does not exist: the cell has {kind}[1] to "
                              f"{kind}[{N_OUTPUTS}]", e)
        return int(value)

    def _value(self, e: n.Expr, frame: CallFrame, io: IOState):
        if isinstance(e, (n.Number, n.Bool)):
            return e.value
        if isinstance(e, n.Name):
            if e.name == "TIMEDOUT":
                return self._timed_out
            if e.name not in frame.vars:
                raise self._error(f"variable {e.text} is used before its VAR line ran", e)
            return frame.vars[e.name]
        if isinstance(e, n.Input):
            return io.input(self._index(e.index, frame, "DI"))
        if isinstance(e, n.Unary):
            v = self._value(e.operand, frame, io)
            return -v if e.op == "-" else not v
        if isinstance(e, n.Function):
            return self._function(e, [float(self._value(a, frame, io)) for a in e.args])
        # A chain (1 + 2 + 3 ...) is as deep as it is long, to the left: evaluate it in a loop
        # from its innermost left operand up (everything else the parser keeps shallow).
        chain = [e]
        while isinstance(chain[-1].left, n.Binary):
            chain.append(chain[-1].left)
        value = self._value(chain[-1].left, frame, io)
        for b in reversed(chain):
            value = self._binary(b, value, frame, io)
        return value

    def _binary(self, e: n.Binary, a, frame: CallFrame, io: IOState):
        """The value of ``e`` whose left operand has the value ``a``."""
        if e.op == "AND":
            return bool(a) and bool(self._value(e.right, frame, io))
        if e.op == "OR":
            return bool(a) or bool(self._value(e.right, frame, io))
        b = self._value(e.right, frame, io)
        op = e.op
        if op in ("/", "MOD") and b == 0:
            raise self._error("division by zero", e)
        result = {"+": lambda: a + b, "-": lambda: a - b, "*": lambda: a * b,
                  "/": lambda: a / b, "MOD": lambda: math.fmod(a, b),
                  "=": lambda: a == b, "<>": lambda: a != b, "<": lambda: a < b,
                  ">": lambda: a > b, "<=": lambda: a <= b, ">=": lambda: a >= b}[op]()
        if isinstance(result, float) and not math.isfinite(result):
            raise self._error("the result is too large to be a number", e)
        return result

    def _function(self, e: n.Function, args: list[float]) -> float:
        x = args[0]
        if e.name == "SQRT" and x < 0:
            raise self._error(f"SQRT of a negative number ({x:g})", e)
        return {"ABS": lambda: abs(x), "SQRT": lambda: math.sqrt(x),
                "SIN": lambda: math.sin(math.radians(x)), "COS": lambda: math.cos(math.radians(x)),
                "ROUND": lambda: float(math.floor(x + 0.5)),
                "MIN": lambda: min(args), "MAX": lambda: max(args)}[e.name]()
