"""Virtual digital I/O: 16 inputs the pendant sets (simulated sensors), 16 outputs programs set."""

from __future__ import annotations

import threading

from controller.errors import CommandError

N_INPUTS = 16
N_OUTPUTS = 16


class VirtualIO:
    """Thread-safe boolean inputs DI[1..16] and outputs DO[1..16] (1-based like the programs)."""

    def __init__(self, n_inputs: int = N_INPUTS, n_outputs: int = N_OUTPUTS):
        self._inputs = [False] * n_inputs
        self._outputs = [False] * n_outputs
        self._lock = threading.Lock()

    @staticmethod
    def _check(kind: str, index: int, n: int) -> int:
        if isinstance(index, bool) or not isinstance(index, int) or not 1 <= index <= n:
            raise CommandError(f"{kind}[{index}] does not exist: use an index from 1 to {n}")
        return index - 1

    def set_input(self, index: int, value: bool) -> None:
        i = self._check("DI", index, len(self._inputs))
        with self._lock:
            self._inputs[i] = bool(value)

    def set_output(self, index: int, value: bool) -> None:
        i = self._check("DO", index, len(self._outputs))
        with self._lock:
            self._outputs[i] = bool(value)

    def input(self, index: int) -> bool:
        return self._inputs[self._check("DI", index, len(self._inputs))]

    def output(self, index: int) -> bool:
        return self._outputs[self._check("DO", index, len(self._outputs))]

    @property
    def inputs(self) -> tuple[bool, ...]:
        with self._lock:
            return tuple(self._inputs)

    @property
    def outputs(self) -> tuple[bool, ...]:
        with self._lock:
            return tuple(self._outputs)
