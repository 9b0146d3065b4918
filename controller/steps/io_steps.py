"""The I/O steps of a program run and the inputs' state: set an output, dwell, wait for inputs.

The interpreter yields them (``controller.language``), the service side passes them on between
planned segments, and the motion kernel executes them in its cycle: so they live here, below
both, and load nothing of either (a :class:`WaitInput`'s condition is an
:class:`InputCondition`, a truth table, so it crosses the pipe to the kernel's process).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

from controller.steps.source import SourceRef

N_INPUTS = 16
N_OUTPUTS = 16


@dataclass(frozen=True)
class IOState:
    """What the runtime tells the interpreter at each :meth:`Interpreter.next` call.

    inputs : the 16 digital inputs DI[1]..DI[16] (``inputs[0]`` is DI[1]); shorter tuples are
        padded with False.
    timed_out : True when the previous action was a :class:`WaitInput` and it ended because its
        timeout expired (the program sees this as ``TIMEDOUT``); ignored otherwise.
    """

    inputs: tuple[bool, ...] = (False,) * N_INPUTS
    timed_out: bool = False

    def input(self, index: int) -> bool:
        """DI[index], 1-based."""
        return bool(self.inputs[index - 1]) if 1 <= index <= len(self.inputs) else False


@dataclass(frozen=True)
class SetOutput:
    """``SET DO[index]=value``: switch digital output ``index`` (1-based) on or off."""

    index: int
    value: bool
    source: SourceRef


@dataclass(frozen=True)
class WaitTime:
    """``WAIT 0.5s``: dwell ``seconds`` after the preceding motion has stopped."""

    seconds: float
    source: SourceRef


@dataclass(frozen=True)
class WaitInput:
    """``WAIT DI[3]=ON TIMEOUT=5s``: wait until :meth:`satisfied` is true for the inputs.

    timeout : seconds, or None to wait for ever. When the timeout expires, call the
        interpreter's ``next`` with ``IOState(..., timed_out=True)``; the program can test it
        with ``IF TIMEDOUT THEN``.
    """

    condition: Callable[[Sequence[bool]], bool] = field(repr=False)
    text: str
    timeout: float | None
    source: SourceRef

    def satisfied(self, inputs: Sequence[bool]) -> bool:
        """Whether the awaited condition holds for ``inputs`` (DI[1]..DI[16])."""
        return bool(self.condition(inputs))


@dataclass(frozen=True)
class InputCondition:
    """A WAIT's condition as a truth table over the inputs it reads (picklable, so that a
    motion kernel in another process can evaluate it every cycle).

    ``indices`` are the 1-based inputs the condition reads; ``holds`` the bit patterns (bit k =
    DI[indices[k]]) for which it is true. Variables in the condition are fixed while the program
    waits, so the inputs are all that can change.
    """

    indices: tuple[int, ...]
    holds: frozenset[int]

    def __call__(self, inputs: Sequence[bool]) -> bool:
        bits = 0
        for k, i in enumerate(self.indices):
            if 1 <= i <= len(inputs) and inputs[i - 1]:
                bits |= 1 << k
        return bits in self.holds
