"""The interpreter: runs a checked program one instruction at a time.

This is the seam with the runtime (the virtual controller). The runtime owns time, motion and
I/O; the interpreter owns the program's control flow, variables, TOOL/FRAME/SPEED state and
call stack. It never blocks, sleeps or plans: each :meth:`Interpreter.next` call executes
instructions until one of them needs the outside world, and returns that as an action.

Usage::

    from controller.language import ProgramLibrary, Interpreter, IOState
    from controller.language.actions import Motion, SetOutput, WaitTime, WaitInput

    library = ProgramLibrary("programs", robot)      # finds NAME.prg in that folder (for CALL)
    program = library.load("pick_place")              # parse + check; raises ProgramErrors
    interp = Interpreter(program, robot, library)     # a program with errors never gets here

    io = IOState(inputs=(False,) * 16)
    while (action := interp.next(io)) is not None:
        interp.line            # 1-based line of the instruction that produced ``action``
        interp.stack           # [SourceRef, ...] outermost program first, current last
        if isinstance(action, Motion):     planner/runtime executes action.request
        elif isinstance(action, SetOutput): outputs[action.index - 1] = action.value
        elif isinstance(action, WaitTime):  dwell action.seconds (after motion has stopped)
        elif isinstance(action, WaitInput): poll action.satisfied(inputs) until true, or until
                                            action.timeout [s] passes: then
                                            io = IOState(inputs, timed_out=True)
        io = IOState(inputs=current_inputs)  # fresh inputs for IF/WHILE/WAIT decisions
    # None: the program has ended (interp.finished is True)

Actions (``controller.language.actions``), each with ``.source`` (a ``SourceRef``: file, line,
column, instruction text):

- ``Motion(request)``: ``request`` is a planner ``MoveJ/MoveL/MoveC/MoveS`` in SI units and world
  coordinates (the program's FRAME applied, its TOOL in ``request.tool``, SPEED already folded
  into the speeds, zones in metres). The interpreter does not wait for the move: the next call
  returns the next action, so the runtime can look ahead for blending. ``WaitTime`` and
  ``WaitInput`` mean "after the motion so far has finished".
- ``SetOutput(index, value)``: digital output DO[index] (1..16).
- ``WaitTime(seconds)``.
- ``WaitInput(condition, text, timeout)``: ``text`` is the condition as written (for the pendant).

State the runtime may read: ``interp.finished``; ``interp.file`` (the program now running, a
CALLed one included); ``interp.tool`` (flange2tcp (4, 4) of the active TOOL, None for TOOL0) and
``interp.world2frame`` (the active FRAME, None for WORLD), e.g. to teach in the program's frame;
``interp.speed_scale`` (SPEED as a fraction); ``interp.payload`` (the last LOAD, a
:class:`~controller.robot.dynamics.Payload`, also on each ``Motion``; None before the first
LOAD: the cabinet's active load, ``set_load``, applies); ``interp.supervision`` (the last
SUPERVISION: six collision sensitivities in %, also on each ``Motion``; None before the first:
the cabinet's setting applies) and ``interp.retract`` (its ``RETRACT=`` [m], None when it gave
none). A CALLed program starts with its caller's TOOL, FRAME, SPEED,
LOAD and SUPERVISION; what it selects ends with it.

Run / step / hold / resume: the runtime decides when to call ``next``. A step is one call: it
runs to the next instruction that acts (a motion, SET or WAIT); the logic between (VAR, IF,
loops, CALL) takes no time and does not stop. Holding is not calling; resuming is calling
again. ``interp.line`` and ``interp.stack`` always say where the program is (the instruction
that produced the last action, or the next one to run before the first call).
``Interpreter(..., start_line=n)`` starts at a top-level instruction (not inside a block); the
VAR/TOOL/FRAME/SPEED/SUPERVISION/assignment lines above it are executed silently first, motions and I/O
above it are skipped.

Errors at run time are ``ProgramError`` with the position of the instruction:
- a runaway loop: more than ``step_limit`` instructions (default 100 000) without a motion or a
  WAIT raises "endless loop: ...";
- CALL deeper than ``max_call_depth`` (default 16) raises "CALL nesting deeper than 16 ...";
- a computed point (``OFFS``) outside the workspace, a computed speed, zone or ACC out of
  range, a division by zero, an I/O index out of range: raised when executed.
After an error the interpreter is finished; ``next`` returns None.

This module holds the control flow (blocks, loops, CALL, the step limit); expressions are
evaluated in :mod:`~controller.language.evaluation`, motion instructions become planner
requests in :mod:`~controller.language.motion_requests`.
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from controller.errors import ProgramError, ProgramErrors
from controller.language import nodes as n
from controller.language.actions import Action, IOState, Motion, SetOutput, WaitInput, WaitTime
from controller.language.checker import check_program
from controller.language.errorlog import merge
from controller.language.evaluation import CallFrame, ExpressionEvaluator
from controller.language.motion_requests import MotionRequests
from controller.language.points import Reach, cart_to_matrix
from controller.language.units import to_si
from controller.robot.dynamics import Payload
from controller.robot.sensitivity import MAX_RETRACT, sensitivities
from controller.planner.requests import SourceRef

STEP_LIMIT = 100_000
MAX_CALL_DEPTH = 16


class Interpreter(ExpressionEvaluator, MotionRequests):
    """Runs one checked program (and the programs it CALLs); see the module docstring."""

    def __init__(self, program: n.Program, robot, library=None, *, start_line: int | None = None,
                 step_limit: int = STEP_LIMIT, max_call_depth: int = MAX_CALL_DEPTH):
        errors = merge(program.syntax_errors, check_program(program, robot, library))
        if errors:
            raise ProgramErrors(errors)
        self.program = program
        self.robot = robot
        self.library = library
        self.step_limit = step_limit
        self.max_call_depth = max_call_depth
        self._reach = Reach(robot)
        self._frames = [CallFrame(program)]
        self._io = IOState()
        self._timed_out = False
        self._steps = 0
        self._loops: list[tuple[n.Node, n.Program]] = []
        self._finished = False
        self.tool: np.ndarray | None = None          # flange2tcp of the active TOOL (None: TOOL0)
        self.world2frame: np.ndarray | None = None   # the active FRAME (None: WORLD)
        self.speed_scale = 1.0                       # SPEED, as a fraction
        self.payload: Payload | None = None          # LOAD; None: the cabinet's active load
        #: SUPERVISION: six collision sensitivities [%]; None: the cabinet's setting
        self.supervision: tuple[float, ...] | None = None
        #: SUPERVISION's RETRACT= [m] (0 off); None: the cabinet's setting
        self.retract: float | None = None
        start = self._start_index(start_line)
        self._frames[0].node = program.body[start] if start < len(program.body) else program
        self._gen = self._main(start)

    # --- the runtime's side ------------------------------------------------------------------

    def next(self, io: IOState | None = None) -> Action | None:
        """Run to the next action and return it; None once the program has ended."""
        if self._finished:
            return None
        self._io = io if io is not None else IOState()
        try:
            action = next(self._gen)
        except StopIteration:
            self._finished = True
            return None
        except BaseException:
            self._finished = True
            raise
        self._steps = 0
        return action

    @property
    def finished(self) -> bool:
        return self._finished

    @property
    def line(self) -> int:
        """1-based line (in the current program's file) of the current instruction."""
        return self._frames[-1].source().line

    @property
    def file(self) -> str:
        return self._frames[-1].program.file

    @property
    def stack(self) -> list[SourceRef]:
        """Where each program on the call stack is, outermost first."""
        return [f.source() for f in self._frames]

    # --- execution ---------------------------------------------------------------------------

    def _start_index(self, start_line: int | None) -> int:
        body = self.program.body
        if start_line is None:
            return 0
        for i, stmt in enumerate(body):
            if stmt.line == start_line:
                return i
            end = getattr(stmt, "end_line", 0)
            if isinstance(stmt, n.BLOCKS) and stmt.line < start_line <= end:
                kind = type(stmt).__name__.upper()
                raise self._error(f"cannot start at line {start_line}: it is inside the {kind} "
                                  f"at line {stmt.line}; start at line {stmt.line}", stmt)
        raise ProgramError(f"cannot start at line {start_line}: no instruction starts there",
                           self.program.file, max(1, min(start_line, len(self.program.lines) or 1)),
                           1, self._line_text(self.program, start_line))

    def _main(self, start: int) -> Iterator[Action]:
        frame = self._frames[0]
        for stmt in self.program.body[:start]:
            if isinstance(stmt, (n.VarDecl, n.Assign, n.SelectTool, n.SelectFrame, n.Speed, n.Supervision)):
                frame.node = stmt
                yield from self._exec(stmt, frame)
        yield from self._block(self.program.body[start:], frame)

    def _block(self, body: list[n.Statement], frame: CallFrame) -> Iterator[Action]:
        for stmt in body:
            frame.node = stmt
            self._count(stmt)
            yield from self._exec(stmt, frame)

    def _count(self, node: n.Node) -> None:
        self._steps += 1
        if self._steps > self.step_limit:
            program = self._frames[-1].program
            if self._loops:
                node, program = self._loops[-1]     # point at the loop that runs away
            raise ProgramError(f"endless loop: {self.step_limit} instructions ran without a "
                               "motion or a WAIT; make the loop end, or add a WAIT to it",
                               program.file, node.line, node.column,
                               self._line_text(program, node.line))

    def _exec(self, s: n.Statement, frame: CallFrame) -> Iterator[Action]:
        if isinstance(s, n.Move):
            request = self._request(s, frame)
            yield Motion(request, request.source, self.payload, self.supervision, self.retract)
        elif isinstance(s, n.SetOutput):
            index = self._index(s.index, frame, "DO")
            yield SetOutput(index, self._truth(s.value, frame), frame.source())
        elif isinstance(s, n.WaitTime):
            seconds = to_si(self._num(s.duration.expr, frame), s.duration.unit)
            if seconds < 0:
                raise self._error(f"WAIT cannot wait a negative time ({seconds:g}s)", s)
            yield WaitTime(seconds, frame.source())
        elif isinstance(s, n.WaitUntil):
            timeout = None
            if s.timeout is not None:
                timeout = to_si(self._num(s.timeout.expr, frame), s.timeout.unit)

            condition = self._input_condition(s.condition, frame)
            self._timed_out = False
            yield WaitInput(condition, s.text, timeout, frame.source())
            self._timed_out = bool(self._io.timed_out) and timeout is not None
        elif isinstance(s, n.Speed):
            percent = to_si(self._num(s.percent.expr, frame), s.percent.unit)
            if not 0 < percent <= 1:
                raise self._error(f"SPEED is above 0% and at most 100%, got {percent * 100:g}%", s)
            self.speed_scale = percent
        elif isinstance(s, n.Load):
            mass, *cog = (self._num(e, frame) for e in (s.mass, *s.cog))
            try:
                self.payload = Payload.of(mass, np.array(cog) * 1e-3)
            except ValueError as exc:
                raise self._error(f"LOAD: {exc}", s) from None
        elif isinstance(s, n.Supervision):
            try:
                self.supervision = sensitivities([self._num(e, frame) for e in s.percent])
            except ValueError as exc:
                raise self._error(f"SUPERVISION: {exc}", s) from None
            self.retract = None
            if s.retract is not None:
                self.retract = to_si(self._num(s.retract.expr, frame), s.retract.unit)
                if not 0.0 <= self.retract <= MAX_RETRACT:
                    raise self._error(f"SUPERVISION: RETRACT= is 0mm (off) to {MAX_RETRACT * 1e3:g}mm, got "
                                      f"{self.retract * 1e3:g}mm", s)
        elif isinstance(s, n.SelectTool):
            self.tool = None if s.name == "TOOL0" else self._named(s, "TOOL", frame)
        elif isinstance(s, n.SelectFrame):
            self.world2frame = None if s.name == "WORLD" else self._named(s, "FRAME", frame)
        elif isinstance(s, (n.VarDecl, n.Assign)):
            if isinstance(s, n.Assign) and s.name not in frame.vars:
                raise self._error(f"variable {s.text} is used before its VAR line ran", s)
            frame.vars[s.name] = self._num(s.value, frame)
        elif isinstance(s, n.If):
            yield from self._block(s.then if self._truth(s.condition, frame) else s.orelse, frame)
        elif isinstance(s, (n.While, n.For, n.Loop)):
            self._loops.append((s, frame.program))
            try:
                yield from self._loop(s, frame)
            finally:
                self._loops.pop()
        elif isinstance(s, n.Call):
            yield from self._call(s, frame)

    def _named(self, s: n.SelectTool | n.SelectFrame, kind: str, frame: CallFrame) -> np.ndarray:
        """The (4, 4) of a TOOL or FRAME: the program's POINTS entry, else the cell's table."""
        pdef = frame.program.points.get(s.name)
        if pdef is not None:
            return cart_to_matrix(pdef.cart)
        table = self.library.cell_table()[0] if self.library is not None else None
        matrix = table.transform(kind, s.name) if table is not None else None
        if matrix is None:      # the table changed since the check
            raise self._error(f"{kind} {s.text}: the cell's table has no {kind.lower()} "
                              f"{s.text} any more: add it again, or check the program", s)
        return matrix

    def _loop(self, s: n.Statement, frame: CallFrame) -> Iterator[Action]:
        if isinstance(s, n.For):
            yield from self._for(s, frame)
            return
        if isinstance(s, n.While):
            while self._truth(s.condition, frame):
                yield from self._block(s.body, frame)
                frame.node = s
                self._count(s)
            return
        count = None if s.count is None else self._num(s.count, frame)
        if count is not None and (count < 0 or count != int(count)):
            raise self._error(f"LOOP repeats a whole number of times, got {count:g}", s)
        i = 0
        while count is None or i < count:
            yield from self._block(s.body, frame)
            frame.node = s
            self._count(s)
            i += 1

    def _for(self, s: n.For, frame: CallFrame) -> Iterator[Action]:
        value = self._num(s.start, frame)
        stop = self._num(s.stop, frame)
        step = 1.0 if s.step is None else self._num(s.step, frame)
        if step == 0:
            raise self._error("STEP 0 never reaches the end of the FOR", s)
        while (value <= stop + 1e-9) if step > 0 else (value >= stop - 1e-9):
            frame.vars[s.var] = value
            yield from self._block(s.body, frame)
            frame.node = s
            self._count(s)
            value = frame.vars[s.var] + step

    def _call(self, s: n.Call, frame: CallFrame) -> Iterator[Action]:
        if self.library is None:
            raise self._error(f"CALL {s.text}: no programs folder to find it in", s)
        if len(self._frames) >= self.max_call_depth:
            raise self._error(f"CALL nesting deeper than {self.max_call_depth}: a program calls "
                              "itself (or a cycle of programs) without end", s)
        try:
            callee = self.library.load(s.name)
        except ProgramError as exc:
            raise self._error(f"CALL {s.text}: {exc.location}: {exc.message}", s) from None
        inner = CallFrame(callee)
        self._frames.append(inner)
        # The callee starts with the caller's TOOL, FRAME and SPEED; what it selects ends with
        # it, so the caller's points mean after the CALL what they meant before (and what the
        # checker, reading the caller's text, assumed).
        saved = (self.tool, self.world2frame, self.speed_scale, self.payload, self.supervision, self.retract)
        try:
            yield from self._block(callee.body, inner)
        finally:
            self._frames.pop()
            self.tool, self.world2frame, self.speed_scale, self.payload, self.supervision, self.retract = saved

    # --- errors --------------------------------------------------------------------------------

    @staticmethod
    def _line_text(program: n.Program, line: int) -> str:
        return program.lines[line - 1] if 1 <= line <= len(program.lines) else ""

    def _error(self, message: str, node: n.Node) -> ProgramError:
        program = self._frames[-1].program if self._frames else self.program
        return ProgramError(message, program.file, node.line, node.column,
                            self._line_text(program, node.line))


MAX_DRY_ACTIONS = 100_000


def dry_run(interp: Interpreter, inputs: tuple[bool, ...] = (False,) * 16,
            max_actions: int = MAX_DRY_ACTIONS) -> list[Action]:
    """Every action of a run without a robot, for planning and tests.

    Inputs stay as given (IF and WHILE read them), except that every ``WAIT`` for an input is
    taken as satisfied at once (the part arrives, the sensor answers), so no timeout happens.
    A program that has not ended after ``max_actions`` actions (a LOOP without end) is an error
    at the instruction it was at: planning needs a program that ends.
    """
    io = IOState(inputs=tuple(inputs))
    actions: list[Action] = []
    while (action := interp.next(io)) is not None:
        actions.append(action)
        if len(actions) >= max_actions:
            src = interp.stack[-1]
            program = interp._frames[-1].program
            raise ProgramError(f"the program has not ended after {max_actions} motions and I/O "
                               "actions: to plan it, make its loops end (LOOP n, WHILE with a "
                               "condition)", src.file, src.line, src.column,
                               Interpreter._line_text(program, src.line))
    return actions
