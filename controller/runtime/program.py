"""One run of a program: the interpreter's actions turned into planned segments and I/O steps.

The interpreter (``controller.language``) yields one action per instruction that touches the
world. A run collects consecutive motions into one batch (so the planner can blend them), plans
the batch *outside* the cyclic loop (a worker thread in realtime, at once in lockstep), and then
queues the batch's trajectory followed by the non-motion action that ended it. The interpreter is
asked for more only when the queue is empty, so ``IF DI[..]`` and ``WAIT`` see the inputs as they
are after the preceding motion, never ahead of it.

:meth:`ProgramRun.tick` is what the cyclic loop calls: it advances the current step by one
period and returns the setpoint (or None to stay where the robot is). Hold and stop only change
the target rate of the trajectory executor, so the robot stops on the path.
"""

from __future__ import annotations

import math
from collections import deque
from concurrent.futures import Future
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from controller.language.actions import IOState, Motion, SetOutput, WaitInput, WaitTime
from controller.planner.requests import JointTarget, MoveC, MoveJ, MoveL, MoveS
from controller.runtime.executor import TrajectoryExecutor, rate_limits
from controller.runtime.modes import T1_JOINT_FRACTION, T1_TCP_SPEED

#: Most motions planned as one batch (a program looping over motions without I/O still runs).
MAX_BATCH = 32
#: Speed of approach moves (start from a line, return to the path after a fault) as VJ fraction.
APPROACH_VELOCITY = 0.10
#: Off the path by more than this [rad] (any joint) after a stop: return to it before continuing.
RESUME_TOLERANCE = math.radians(0.01)


def speed_cap(traj, robot, reduced: bool) -> float:
    """Largest time-scale that keeps ``traj`` within T1 speeds (1 when not reduced)."""
    if not reduced or len(traj) < 2:
        return 1.0
    cap = 1.0
    v_tcp = float(np.max(traj.tcp_speed))
    if v_tcp > T1_TCP_SPEED:
        cap = min(cap, T1_TCP_SPEED / v_tcp)
    qd = np.max(np.abs(traj.qd), axis=0)
    ratio = np.max(qd / (T1_JOINT_FRACTION * robot.limits.velocity))
    if ratio > 1.0:
        cap = min(cap, 1.0 / ratio)
    return cap


@dataclass
class Segment:
    """A planned trajectory being (or to be) executed."""

    traj: object
    executor: TrajectoryExecutor
    approach: bool = False
    recorded: bool = False     # already in ProgramRun.trajectories (a resumed segment is not twice)

    @property
    def line(self) -> int:
        return self.executor.line


@dataclass
class Dwell:
    action: WaitTime
    remaining: float = field(default=0.0)


@dataclass
class Await:
    action: WaitInput
    waited: float = 0.0


def _final_target(request):
    if isinstance(request, (MoveJ, MoveL, MoveC)):
        return request.target
    if isinstance(request, MoveS):
        return request.points[-1]
    raise TypeError(f"not a motion request: {request!r}")


class ProgramRun:
    """The state of one program execution (owned by the controller, ticked by its loop).

    Parameters
    ----------
    interpreter : controller.language.Interpreter
    planner : an object with ``plan(requests, q_start, t1) -> Trajectory`` (a PlannerService)
    robot : RobotModel
    io : VirtualIO
    q_start : (6,) joints where the robot is [rad]
    reduced : T1 speeds
    submit : runs a callable and returns a Future (a worker thread, or at once in lockstep)
    step_mode : stop after each instruction
    approach : the first motion becomes a slow joint move to its target (start from a line)
    """

    def __init__(self, interpreter, planner, robot, io, q_start: np.ndarray, reduced: bool,
                 submit: Callable[[Callable], Future], step_mode: bool = False, approach: bool = False):
        self.interp = interpreter
        self.planner = planner
        self.robot = robot
        self.io = io
        self.reduced = reduced
        self.submit = submit
        self.step_mode = step_mode
        self.approach = approach
        self.q_end = np.array(q_start, dtype=float)
        self.steps: deque = deque()
        self.current = None
        self.future: Future | None = None
        self.pending = None          # a non-motion action taken from the interpreter, not yet queued
        self.timed_out = False
        self.held = False
        self.aborting = False
        self.finished = False
        self.step_done = False
        self.interrupted = False     # stopped off the path (fault, E-stop): continue returns first
        self.error: Exception | None = None
        self.trajectories: list = []   # every planned segment, in order (for export)

    # --- planning (worker side) -----------------------------------------------------------

    def _segment(self, requests: list, q_start: np.ndarray, approach: bool = False) -> Segment:
        traj = self.planner.plan(requests, q_start, t1=self.reduced)
        rate, accel = rate_limits(traj.qd, self.robot.limits.acceleration, self.robot.limits.jerk)
        executor = TrajectoryExecutor(traj.t - traj.t[0], traj.q, _lines(traj), rate, accel,
                                      cap=speed_cap(traj, self.robot, self.reduced), initial_rate=1.0)
        return Segment(traj, executor, approach)

    def _next_action(self):
        io = IOState(inputs=self.io.inputs, timed_out=self.timed_out)
        self.timed_out = False
        return self.interp.next(io)

    def prepare(self) -> list:
        """Take actions up to the next non-motion one (or one instruction in step mode), plan."""
        motions = []
        action = None
        while len(motions) < MAX_BATCH:
            action = self._next_action()
            if action is None:
                break
            if isinstance(action, Motion):
                request = action.request
                if self.approach:
                    self.approach = False
                    target = _final_target(request)
                    seg = self._segment([MoveJ(target=target, velocity=APPROACH_VELOCITY,
                                               source=request.source)], self.q_end, approach=True)
                    self.q_end = seg.traj.q[-1]
                    return [seg]
                motions.append(request)
                action = None
                if self.step_mode:
                    break
                continue
            break
        steps: list = []
        if motions:
            seg = self._segment(motions, self.q_end)
            self.q_end = seg.traj.q[-1]
            steps.append(seg)
        if action is not None:
            steps.append(action)
        return steps

    def plan_approach(self, q_now: np.ndarray) -> Segment | None:
        """After a stop off the path (fault, E-stop): a slow joint move from ``q_now`` back to
        where the path was left, or None when the robot is still on it (no state changes)."""
        if isinstance(self.current, Segment):
            q_path = self.current.executor.setpoint()
        else:
            q_path = self.q_end
        if np.max(np.abs(np.asarray(q_now) - q_path)) <= RESUME_TOLERANCE:
            return None
        return self._segment([MoveJ(target=JointTarget(np.array(q_path)), velocity=APPROACH_VELOCITY)],
                             np.asarray(q_now, dtype=float), approach=True)

    def insert_approach(self, seg: Segment | None) -> None:
        """Queue the way back (from :meth:`plan_approach`) before the interrupted segment."""
        if isinstance(self.current, Segment):
            self.current.executor.ramp.reset(0.0)
            self.steps.appendleft(self.current)
            self.current = None
        if seg is not None:
            self.steps.appendleft(seg)

    def set_reduced(self, reduced: bool) -> None:
        """The mode changed (while held): re-cap every segment not yet finished."""
        self.reduced = reduced
        for seg in [self.current, *self.steps]:
            if isinstance(seg, Segment):
                seg.executor.cap = speed_cap(seg.traj, self.robot, reduced)

    # --- the cycle (loop side) ------------------------------------------------------------

    def _advance(self) -> bool:
        """Make the next step current; False when none is ready (planning, or finished)."""
        if self.steps:
            self.current = self.steps.popleft()
            if isinstance(self.current, WaitTime):
                self.current = Dwell(self.current, self.current.seconds)
            elif isinstance(self.current, WaitInput):
                self.current = Await(self.current)
            elif isinstance(self.current, Segment) and not (self.current.approach or self.current.recorded):
                self.current.recorded = True
                self.trajectories.append(self.current.traj)
            return True
        if self.future is None:
            if self.interp.finished and self.pending is None:
                self.finished = True
                return False
            if self.held or self.aborting:
                return False
            self.future = self.submit(self.prepare)
        if not self.future.done():
            return False
        future, self.future = self.future, None
        try:
            steps = future.result()
        except Exception as exc:   # a ProgramError or PlanningError at run time
            self.error = exc
            self.finished = True
            return False
        if not steps:
            self.finished = True
            return False
        self.steps.extend(steps)
        return self._advance()

    def tick(self, dt: float, rate: float) -> np.ndarray | None:
        """One period; returns the setpoint of a moving segment or None (stay put)."""
        target = 0.0 if (self.held or self.aborting) else rate
        for _ in range(4):   # a few instantaneous steps (SET) may follow each other in one period
            if self.current is None:
                if self.aborting or (self.step_done and self.step_mode):
                    return None
                if not self._advance():
                    return None
            cur = self.current
            if isinstance(cur, Segment):
                q = cur.executor.step(dt, target)
                if cur.executor.done:
                    self.current = None
                    if self.step_mode and not cur.approach:
                        self.step_done = True
                elif self.aborting and cur.executor.stopped:
                    self.current = None
                return q
            if self.held or self.aborting:
                return None
            if isinstance(cur, SetOutput):
                self.io.set_output(cur.index, cur.value)
                self.current = None
                if self.step_mode:
                    self.step_done = True
                continue
            if isinstance(cur, Dwell):
                cur.remaining -= dt
                if cur.remaining <= 1e-12:
                    self.current = None
                    if self.step_mode:
                        self.step_done = True
                return None
            if isinstance(cur, Await):
                cur.waited += dt
                if cur.action.satisfied(self.io.inputs):
                    self.current = None
                elif cur.action.timeout is not None and cur.waited >= cur.action.timeout - 1e-12:
                    self.timed_out = True
                    self.current = None
                if self.current is None and self.step_mode:
                    self.step_done = True
                return None
            raise TypeError(f"unknown program step {cur!r}")
        return None

    # --- what the snapshot shows ----------------------------------------------------------

    @property
    def moving(self) -> bool:
        return isinstance(self.current, Segment) and not self.current.executor.stopped

    @property
    def line(self) -> int:
        cur = self.current
        if isinstance(cur, Segment):
            return cur.line
        if isinstance(cur, (Dwell, Await)):
            return cur.action.source.line
        if isinstance(cur, SetOutput):
            return cur.source.line
        return int(getattr(self.interp, "line", 0) or 0)

    @property
    def waiting_for(self) -> str | None:
        if isinstance(self.current, Await):
            return self.current.action.text
        return None


def _lines(traj) -> np.ndarray:
    """Program line of each sample of a planner Trajectory (0 where unknown)."""
    if not getattr(traj, "sources", None):
        return np.zeros(len(traj), dtype=int)
    per_move = np.array([(s.line if s is not None else 0) for s in traj.sources], dtype=int)
    return per_move[traj.move]
