"""Cycle-time bookkeeping: how long a program's cycle took, the best one, and per instruction.

A programmer speeds a program up by looking at where its cycle spends its time. The runtime
tells a :class:`CycleTimer` when a cycle starts (a run from the program's first instruction),
every controller period which instruction the period belonged to (the line of the trajectory
sample being executed, or of the WAIT or SET being served), and when the cycle ends. The timer
keeps, per program, the last complete cycle and the best comparable one.

Periods are added as durations (``tick(dt, ...)``), never read from a clock, so a lockstep
cabinet and a real-time one give the same figures. A cycle that was held, or that ran in
another operating mode, is no measure of the program: it is kept as the last cycle but never
becomes the best one, and best cycles are kept per mode (T1's reduced speed is no AUTO cycle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

#: Most distinct instructions (file, line) one cycle keeps apart; more fold into one entry.
MAX_INSTRUCTIONS = 10_000
#: Longest period accepted by :meth:`CycleTimer.tick` [s].
MAX_PERIOD = 1.0
OTHER = ("", 0)    # the entry the instructions beyond MAX_INSTRUCTIONS fold into


@dataclass(frozen=True)
class InstructionTime:
    """Time [s] spent on one instruction in a cycle, and how many times it ran there (loops)."""

    file: str
    line: int
    seconds: float
    runs: int


@dataclass(frozen=True)
class Cycle:
    """One cycle of a program.

    ``seconds`` is the whole cycle [s] (held time included), ``held`` the part of it spent
    held [s]; ``instructions`` are in the order they first ran. ``complete`` is False for a
    cycle stopped before its end.
    """

    program: str
    mode: str
    seconds: float
    held: float
    instructions: tuple[InstructionTime, ...]
    complete: bool

    @property
    def comparable(self) -> bool:
        """A measure of the program: complete and never held."""
        return self.complete and self.held == 0.0

    def slowest(self, count: int = 10) -> list[InstructionTime]:
        """The ``count`` instructions that took the longest, longest first."""
        return sorted(self.instructions, key=lambda i: (-i.seconds, i.file, i.line))[:count]

    def time_of(self, file: str, line: int) -> float:
        """Seconds spent on the instruction at ``file:line`` (0 if it did not run)."""
        return next((i.seconds for i in self.instructions if (i.file, i.line) == (file, line)),
                    0.0)


def compare(cycle: Cycle, reference: Cycle) -> list[tuple[str, int, float, float]]:
    """Per instruction of either cycle: ``(file, line, seconds in cycle, seconds in reference)``,
    largest difference first, for "where did this cycle lose time against the best"."""
    keys = list(dict.fromkeys([(i.file, i.line) for i in cycle.instructions]
                              + [(i.file, i.line) for i in reference.instructions]))
    rows = [(f, ln, cycle.time_of(f, ln), reference.time_of(f, ln)) for f, ln in keys]
    return sorted(rows, key=lambda r: (-(r[2] - r[3]), r[0], r[1]))


@dataclass
class _Running:
    program: str
    mode: str
    seconds: float = 0.0
    held: float = 0.0
    times: dict[tuple[str, int], list] = field(default_factory=dict)   # key -> [seconds, runs]
    previous: tuple[str, int] | None = None


class CycleTimer:
    """Counts the cycles of programs; see the module docstring for how the runtime feeds it."""

    def __init__(self) -> None:
        self._running: _Running | None = None
        self._last: dict[str, Cycle] = {}
        self._best: dict[tuple[str, str], Cycle] = {}

    @property
    def running(self) -> bool:
        return self._running is not None

    @property
    def elapsed(self) -> float:
        """Seconds of the cycle in progress (0 when none)."""
        return self._running.seconds if self._running is not None else 0.0

    def start(self, program: str, mode: str) -> None:
        """A cycle of ``program`` starts (a run from its first instruction) in ``mode``; a cycle
        still running is ended as incomplete."""
        if not program or len(program) > 255:
            raise ValueError(f"program must be a name of 1 to 255 characters, got {program!r}")
        if self._running is not None:
            self.abort()
        self._running = _Running(program.upper(), str(mode))

    def tick(self, dt: float, file: str, line: int, held: bool = False) -> None:
        """One controller period ``dt`` [s] spent on the instruction at ``file:line`` (held or
        not). A period with ``line`` 0 (between instructions) counts for the cycle only."""
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0.0 <= dt <= MAX_PERIOD):
            raise ValueError(f"dt must be a period of 0 to {MAX_PERIOD} s, got {dt!r}")
        run = self._running
        if run is None:
            return
        run.seconds += dt
        if held:
            run.held += dt
            return
        if line <= 0:
            run.previous = None
            return
        key = (str(file), int(line))
        if key not in run.times and len(run.times) >= MAX_INSTRUCTIONS:
            key = OTHER
        entry = run.times.setdefault(key, [0.0, 0])
        entry[0] += dt
        if key != run.previous:
            entry[1] += 1
        run.previous = key

    def current(self) -> Cycle | None:
        """The cycle in progress as it stands (``complete`` False), None when none runs."""
        run = self._running
        if run is None:
            return None
        return Cycle(run.program, run.mode, run.seconds, run.held,
                     tuple(InstructionTime(f, ln, s, n) for (f, ln), (s, n) in run.times.items()), False)

    def finish(self) -> Cycle | None:
        """The cycle reached the program's end: record it as the last (and maybe the best)."""
        return self._close(complete=True)

    def abort(self) -> Cycle | None:
        """The cycle was stopped before its end: it is the last cycle, never the best."""
        return self._close(complete=False)

    def _close(self, complete: bool) -> Cycle | None:
        run, self._running = self._running, None
        if run is None:
            return None
        cycle = Cycle(run.program, run.mode, run.seconds, run.held,
                      tuple(InstructionTime(f, ln, s, n) for (f, ln), (s, n) in run.times.items()),
                      complete)
        self._last[run.program] = cycle
        best = self._best.get((run.program, run.mode))
        if cycle.comparable and (best is None or cycle.seconds < best.seconds):
            self._best[(run.program, run.mode)] = cycle
        return cycle

    def last(self, program: str) -> Cycle | None:
        """The last cycle of ``program`` (complete or not), None before the first."""
        return self._last.get(program.upper())

    def best(self, program: str, mode: str) -> Cycle | None:
        """The shortest comparable cycle of ``program`` in ``mode``, None before the first."""
        return self._best.get((program.upper(), str(mode)))

    def forget(self, program: str) -> None:
        """Drop the figures of ``program`` (it was edited: the old cycles measure another one)."""
        name = program.upper()
        self._last.pop(name, None)
        for key in [k for k in self._best if k[0] == name]:
            del self._best[key]
