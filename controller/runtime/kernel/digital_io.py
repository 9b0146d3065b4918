"""Virtual digital I/O: 16 inputs (simulated sensors), 16 outputs programs set.

The inputs are set by the pendant (``set_input``) and, when a cell file is attached
(:meth:`VirtualIO.attach`, see :mod:`controller.runtime.kernel.peripherals`), by the simulated cell:
the controller calls :meth:`VirtualIO.tick` once per cycle with its time, before it computes
the setpoint, and the cell's answers to the outputs appear on the inputs.
"""

from __future__ import annotations

import threading

from controller.errors import CommandError
from controller.runtime.kernel.peripherals import CellFile, CellSimulator

N_INPUTS = 16
N_OUTPUTS = 16


class VirtualIO:
    """Thread-safe boolean inputs DI[1..16] and outputs DO[1..16] (1-based like the programs)."""

    def __init__(self, n_inputs: int = N_INPUTS, n_outputs: int = N_OUTPUTS):
        self._inputs = [False] * n_inputs
        self._outputs = [False] * n_outputs
        self._lock = threading.Lock()
        self._cell: CellSimulator | None = None

    def attach(self, peripherals: CellFile | None) -> None:
        """Let the cell file ``peripherals`` drive inputs from the next :meth:`tick` on
        (None detaches it; the inputs keep their states)."""
        with self._lock:
            self._cell = CellSimulator(peripherals) if peripherals is not None else None

    def tick(self, now: float) -> None:
        """One controller cycle at time ``now`` [s]: apply the cell's input changes due now."""
        cell = self._cell
        if cell is None:
            return
        with self._lock:
            for index, value in cell.step(now, tuple(self._outputs)):
                if index <= len(self._inputs):
                    self._inputs[index - 1] = value

    @property
    def driven_inputs(self) -> tuple[int, ...]:
        """The 1-based inputs the attached cell file drives (empty without one)."""
        cell = self._cell
        return cell.driven_inputs if cell is not None else ()

    @property
    def cell_file(self) -> str | None:
        """Path of the attached cell file, or None."""
        cell = self._cell
        return cell.cell.path if cell is not None else None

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
