"""The kernel's side of a program run: one :class:`RunState`, a queue of steps, the executor.

The service side (:mod:`controller.runtime.service.feeder`) runs the interpreter and the planner and
hands the kernel *steps*: planned segments (:class:`SegmentStep`) and the I/O actions between
them (``SetOutput``, ``WaitTime``, ``WaitInput``), all of :mod:`controller.steps`. Each
period :meth:`KernelRun.tick` advances the current step and returns the setpoint; when its queue
runs dry it asks for more through ``request(inputs, timed_out)`` exactly once, so ``IF DI``
and ``WAIT`` see the inputs as they are after the preceding motion, never ahead of it.

The run's life is one enum whose transitions are methods (:meth:`hold`, :meth:`resume`,
:meth:`abort`, :meth:`interrupt`); the API's ``program_state`` is derived from it.
"""

from __future__ import annotations

import enum
import math
from collections import deque
from dataclasses import dataclass
from typing import Callable

import numpy as np

from controller.runtime.kernel.executor import TrajectoryExecutor
from controller.steps import SegmentStep, SetOutput, WaitInput, WaitTime

#: Executed segments a run keeps for stepping back (ABB's StepBack goes back a few instructions).
HISTORY = 32
#: Off the path by more than this [rad] (any joint) after a stop: return to it before continuing.
RESUME_TOLERANCE = math.radians(0.01)
#: Time-scale of a step back, as a fraction of the override (reduced speed).
BACK_RATE = 0.5


class RunState(str, enum.Enum):
    """Where a program run is (the ``program_state`` of the snapshot)."""

    RUNNING = "running"
    STEPPING = "stepping"
    HELD = "held"
    STOPPING = "stopping"
    STOPPED = "stopped"
    INTERRUPTED = "interrupted"     # stopped off the path (fault, E-stop): continue returns first
    DONE = "done"
    ERROR = "error"

    @property
    def ended(self) -> bool:
        return self in (RunState.STOPPED, RunState.DONE, RunState.ERROR)


class Segment:
    """A :class:`~controller.steps.SegmentStep` in the kernel: the planned step and, once it
    starts, the executor that time-scales it (kept with it for stepping back)."""

    __slots__ = ("step", "executor")

    def __init__(self, step: SegmentStep):
        self.step = step
        self.executor: TrajectoryExecutor | None = None

    @property
    def approach(self) -> bool:
        return self.step.approach

    @property
    def payload(self):
        return self.step.payload

    @property
    def supervision(self):
        return self.step.supervision

    @property
    def tool(self) -> np.ndarray | None:
        """The flange2tcp (4, 4) of the move being executed, or None (the robot file's)."""
        st = self.step
        if st.tools is None or st.tool_index is None or not len(st.tool_index):
            return None
        k = self.executor.index if self.executor is not None else 0
        return st.tools[int(st.tool_index[min(k, len(st.tool_index) - 1)])]

    def cap(self, reduced: bool) -> float:
        return self.step.caps[1 if reduced else 0]

    def start(self, reduced: bool) -> TrajectoryExecutor:
        if self.executor is None:
            st = self.step
            self.executor = TrajectoryExecutor(st.t, st.q, st.lines, st.rate, st.accel,
                                               cap=self.cap(reduced), initial_rate=1.0,
                                               file_index=st.file_index)
        return self.executor

    @property
    def line(self) -> int:
        lines = self.step.lines
        return self.executor.line if self.executor is not None else int(lines[0]) if len(lines) else 0

    @property
    def file(self) -> str:
        """The program file of :attr:`line` (a CALLed program's own)."""
        return self.step.file_at(self.executor.index if self.executor is not None else 0)


@dataclass
class _Dwell:
    action: WaitTime
    remaining: float


@dataclass
class _Await:
    action: WaitInput
    waited: float = 0.0


class KernelRun:
    """One program execution inside the kernel.

    Parameters
    ----------
    run_id : identifies the run in messages between service and kernel.
    io : the kernel's VirtualIO.
    request : called with ``(inputs, timed_out)`` when more steps are needed (at most one
        request is outstanding; :meth:`add_steps` or :meth:`fail` answers it).
    reduced : T1 speed caps.
    step_mode : hold after each instruction.
    q_start : (6,) where the robot is [rad] (the path's end until a segment arrives).
    """

    def __init__(self, run_id: int, io, request: Callable[[tuple, bool], None], reduced: bool,
                 step_mode: bool, q_start: np.ndarray):
        self.id = run_id
        self.io = io
        self._request = request
        self.reduced = reduced
        self.step_mode = step_mode
        self.state = RunState.STEPPING if step_mode else RunState.RUNNING
        self.steps: deque = deque()
        self.current = None
        self.waiting = False          # a request for steps is outstanding
        self.exhausted = False        # the service said the program has no more steps
        self.timed_out = False
        self.step_done = False
        self.error: str | None = None
        self.q_path_end = np.array(q_start, dtype=float)
        self.line_hint = 0
        self.file_hint = ""           # the program file of ``line_hint``
        self.history: deque[Segment] = deque(maxlen=HISTORY)   # executed segments, oldest first
        self.backward = False         # stepping back (toward ``stop_at``)
        self.stop_at: float | None = None   # where the current segment's step (back or forward) stops

    # --- fed by the service ---------------------------------------------------------------

    def add_steps(self, steps: list, exhausted: bool) -> None:
        self.waiting = False
        for s in steps:
            if isinstance(s, SegmentStep):
                self.q_path_end = np.array(s.q[-1], dtype=float)
        self.steps.extend(Segment(s) if isinstance(s, SegmentStep) else s for s in steps)
        if exhausted or not steps:
            self.exhausted = True

    def fail(self, text: str) -> None:
        """A run-time error of the interpreter or the planner: the run ends with it."""
        self.waiting = False
        self.exhausted = True
        self.error = text

    # --- transitions ------------------------------------------------------------------------

    def hold(self) -> None:
        if self.state in (RunState.RUNNING, RunState.STEPPING):
            self.state = RunState.HELD

    def resume(self, approach: SegmentStep | None, step_mode: bool) -> None:
        """Continue (or step) from HELD or INTERRUPTED; ``approach`` first returns to the path."""
        if self.state == RunState.INTERRUPTED:
            # the path first: the step it was in (a motion, a WAIT) goes on after the approach
            if self.current is not None:
                if isinstance(self.current, Segment):
                    self.current.executor.ramp.reset(0.0)
                self.steps.appendleft(self.current)
                self.current = None
            if approach is not None:
                self.steps.appendleft(Segment(approach))
        self.step_mode = step_mode
        self.step_done = False
        self.backward = False
        self.stop_at = None
        if step_mode and isinstance(self.current, Segment) and not self.current.approach:
            self.stop_at = self.current.executor.next_boundary()
        self.state = RunState.STEPPING if step_mode else RunState.RUNNING

    def step_back(self) -> int:
        """Start stepping back one instruction along the path just executed (from HELD).

        The current segment runs its time-scaling backward to the start of the instruction it
        is in; at a segment's start the previous executed segment (from :attr:`history`) takes
        over, at its end, and the one it interrupted waits at the front of the queue. I/O steps
        are not undone. Returns the line stepped back to; raises ``ValueError`` when there is
        nothing to step back over."""
        cur = self.current
        if isinstance(cur, Segment) and cur.approach:
            raise ValueError("the robot is returning to the path: let it arrive (step or continue) first")
        seg = cur if isinstance(cur, Segment) and not cur.approach and not cur.executor.at_start else None
        if seg is None:
            if not self.history:
                raise ValueError("nothing to step back over: the program is at the first motion "
                                 f"it executed (the last {HISTORY} segments are kept)")
            if cur is not None:
                self.steps.appendleft(cur)
            seg = self.history.pop()
            self.current = seg
        ex = seg.executor
        self.stop_at = ex.previous_boundary()
        self.backward = True
        self.step_mode = True
        self.step_done = False
        self.state = RunState.STEPPING
        return int(ex.lines[int(np.searchsorted(ex.t, self.stop_at, side="right")) - 1])

    def abort(self) -> None:
        """Stop: a motion on the path ramps down (the run ends once it stands); off the path, or
        in a WAIT, a dwell or a SET not yet done, the robot stands already and the step ends now."""
        if self.state.ended:
            return
        if self.state == RunState.INTERRUPTED or not isinstance(self.current, Segment):
            self.current = None
        self.state = RunState.STOPPING

    def interrupt(self) -> None:
        """The drives stopped the robot, not the path: remember where to resume."""
        if self.state.ended:
            return
        if isinstance(self.current, Segment) and self.current.executor is not None:
            self.current.executor.ramp.reset(0.0)
        self.state = RunState.INTERRUPTED

    def set_reduced(self, reduced: bool) -> None:
        self.reduced = reduced
        for seg in [self.current, *self.steps, *self.history]:
            if isinstance(seg, Segment) and seg.executor is not None:
                seg.executor.cap = seg.cap(reduced)

    # --- the cycle --------------------------------------------------------------------------

    @property
    def holding(self) -> bool:
        return self.state in (RunState.HELD, RunState.STOPPING, RunState.INTERRUPTED)

    def _advance(self) -> bool:
        if self.steps:
            cur = self.steps.popleft()
            if isinstance(cur, WaitTime):
                cur = _Dwell(cur, cur.seconds)
            elif isinstance(cur, WaitInput):
                cur = _Await(cur)
            elif isinstance(cur, Segment):
                ex = cur.start(self.reduced)
                self.stop_at = ex.next_boundary() if self.step_mode and not cur.approach else None
            self.current = cur
            return True
        if self.exhausted or self.holding or self.waiting:
            return False
        self.waiting = True
        timed_out, self.timed_out = self.timed_out, False
        self._request(self.io.inputs, timed_out)
        if self.steps:      # answered at once (lockstep)
            return self._advance()
        return False

    @property
    def finished(self) -> bool:
        """Nothing more to execute: the queue is empty and the program said it has ended."""
        return self.current is None and not self.steps and (self.exhausted or self.error is not None)

    def tick(self, dt: float, rate: float) -> np.ndarray | None:
        """One period; returns the setpoint of a moving segment or None (stay put)."""
        if self.state == RunState.INTERRUPTED or self.state.ended:
            return None
        target = 0.0 if self.holding else rate
        for _ in range(4):   # a few instantaneous steps (SET) may follow each other in one period
            if self.current is None:
                if self.state == RunState.STOPPING or (self.step_done and self.step_mode):
                    return None
                if not self._advance():
                    return None
            cur = self.current
            if isinstance(cur, Segment):
                return self._tick_segment(cur, dt, target)
            if self.holding:
                return None
            if isinstance(cur, SetOutput):
                self.io.set_output(cur.index, cur.value)
                self.line_hint, self.file_hint = cur.source.line, cur.source.file
                self.current = None
                if self.step_mode:
                    self.step_done = True
                continue
            if isinstance(cur, _Dwell):
                cur.remaining -= dt
                if cur.remaining <= 1e-12:
                    self.current = None
                    self.line_hint, self.file_hint = cur.action.source.line, cur.action.source.file
                    if self.step_mode:
                        self.step_done = True
                return None
            if isinstance(cur, _Await):
                cur.waited += dt
                if cur.action.satisfied(self.io.inputs):
                    self.current = None
                elif cur.action.timeout is not None and cur.waited >= cur.action.timeout - 1e-12:
                    self.timed_out = True
                    self.current = None
                if self.current is None:
                    # the cursor stays on the WAIT
                    self.line_hint, self.file_hint = cur.action.source.line, cur.action.source.file
                if self.current is None and self.step_mode:
                    self.step_done = True
                return None
            raise TypeError(f"unknown program step {cur!r}")
        return None

    def _tick_segment(self, cur: Segment, dt: float, target: float) -> np.ndarray:
        ex = cur.executor
        if self.backward:
            target = -BACK_RATE * target
        q = ex.step(dt, target, stop_at=self.stop_at)
        self.line_hint, self.file_hint = ex.line, cur.file
        if self.backward:
            if self.state == RunState.STOPPING and ex.stopped:
                self.current = None              # stopped where the step back was stopped
            elif ex.stopped and (ex.tau == self.stop_at or ex.at_start):
                self.step_done = True
        elif ex.done:
            self.current = None
            if not cur.approach:
                self.history.append(cur)
            if self.step_mode and not cur.approach:
                self.step_done = True
        elif self.state == RunState.STOPPING and ex.stopped:
            self.current = None
        elif self.step_mode and self.stop_at is not None and ex.stopped and ex.tau == self.stop_at:
            self.step_done = True            # one instruction of a batch: held at its end
        return q

    # --- what the snapshot shows ------------------------------------------------------------

    @property
    def moving(self) -> bool:
        return isinstance(self.current, Segment) and not self.current.executor.stopped

    @property
    def line(self) -> int:
        cur = self.current
        if isinstance(cur, Segment):
            return cur.line
        if isinstance(cur, (_Dwell, _Await)):
            return cur.action.source.line
        return self.line_hint

    @property
    def file(self) -> str:
        """The program file :attr:`line` is in (a CALLed program's own; "" when unknown)."""
        cur = self.current
        if isinstance(cur, Segment):
            return cur.file
        if isinstance(cur, (_Dwell, _Await)):
            return cur.action.source.file
        return self.file_hint

    @property
    def awaited(self) -> WaitInput | None:
        """The WAIT for inputs the run is in, or None."""
        return self.current.action if isinstance(self.current, _Await) else None

    @property
    def waiting_for(self) -> str | None:
        return self.current.action.text if isinstance(self.current, _Await) else None

    def path_point(self) -> np.ndarray:
        """Where the path was left: the current segment's setpoint, else the last segment's end."""
        if isinstance(self.current, Segment) and self.current.executor is not None:
            return self.current.executor.setpoint()
        return self.q_path_end.copy()
