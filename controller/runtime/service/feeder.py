"""The service side of a program run: the interpreter's actions turned into planned steps.

The interpreter (``controller.language``) yields one action per instruction that touches the
world. :class:`RunFeeder` collects consecutive motions into one batch (so the planner can blend
them), plans the batch, and returns the batch's :class:`~controller.steps.SegmentStep`
followed by the non-motion action that ended it. The kernel asks for the next batch only when
its queue is empty (:class:`~controller.runtime.kernel.run_state.KernelRun`), with the inputs as they
are then. Every planned trajectory is kept (:attr:`RunFeeder.trajectories`) for export.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from controller.language.actions import Motion
from controller.planner.requests import JointTarget, MoveC, MoveJ, MoveL, MoveS
from controller.robot.dynamics import Payload
from controller.runtime.kernel.executor import rate_limits
from controller.runtime.kernel.operating_modes import T1_JOINT_FRACTION, T1_TCP_SPEED
from controller.runtime.kernel.run_state import RESUME_TOLERANCE
from controller.steps import IOState, SegmentStep

#: Most motions planned as one batch (a program looping over motions without I/O still runs).
MAX_BATCH = 32
#: Speed of approach moves (start from a line, return to the path after a fault) as VJ fraction.
APPROACH_VELOCITY = 0.10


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


def final_target(request):
    if isinstance(request, (MoveJ, MoveL, MoveC)):
        return request.target
    if isinstance(request, MoveS):
        return request.points[-1]
    raise TypeError(f"not a motion request: {request!r}")


def approach_move(request, target=None) -> MoveJ:
    """The slow joint move the controller makes for the operator to ``target`` (default: the
    request's final target) of a program's motion ``request``: under that motion's own TOOL and
    LOAD, so the tool tip, not the flange, goes where the program would take it."""
    return MoveJ(target=final_target(request) if target is None else target, velocity=APPROACH_VELOCITY,
                 tool=request.tool, payload=request.payload, source=request.source)


def _lines(traj) -> np.ndarray:
    """Program line of each sample of a planner Trajectory (0 where unknown)."""
    if not traj.sources:
        return np.zeros(len(traj), dtype=int)
    per_move = np.array([(s.line if s is not None else 0) for s in traj.sources], dtype=int)
    return per_move[traj.move]


def _files(traj) -> tuple[tuple[str, ...], np.ndarray | None]:
    """The program files of a planner Trajectory's lines (distinct, in order) and each sample's
    index into them: a CALLed program's moves carry their own file (None when unknown)."""
    if not traj.sources:
        return (), None
    per_move = [s.file if s is not None else "" for s in traj.sources]
    files = tuple(dict.fromkeys(per_move))
    index = np.array([files.index(f) for f in per_move], dtype=np.int32)
    return files, index[traj.move]


def _same_load(a: Payload | None, b: Payload | None) -> bool:
    return a is b or (a is not None and b is not None and a.same(b))


class RunFeeder:
    """Interpreter and planner of one run (service side).

    Parameters
    ----------
    interpreter : controller.language.Interpreter
    planner : an object with ``plan(requests, q_start, t1) -> Trajectory`` (a PlannerService)
    robot : RobotModel
    q_start : (6,) joints where the robot is [rad]
    approach : the first motion becomes a slow joint move to its target (start from a line)
    active_load : the cabinet's active load when the run starts (``set_load`` or an earlier
        run's LOAD): what the planner checks the torques of moves before the program's first
        LOAD with (None: an empty flange)
    """

    def __init__(self, interpreter, planner, robot, q_start: np.ndarray, approach: bool = False,
                 active_load: Payload | None = None):
        self.interp = interpreter
        self.planner = planner
        self.robot = robot
        self.approach = approach
        self.q_end = np.array(q_start, dtype=float)
        self.trajectories: list = []   # every planned program segment, in order (for export)
        self._pending: Motion | None = None   # a motion with another LOAD: it starts the next batch
        self.payload: Payload | None = None     # the LOAD of the motions planned last (None: none given)
        self.supervision: tuple | None = None   # their SUPERVISION (None: none given)
        self.retract: float | None = None       # and its RETRACT= [m] (None: none given)
        self.active_load = active_load

    def segment(self, requests: list, q_start: np.ndarray, reduced: bool, approach: bool = False,
                payload: Payload | None = None, supervision: tuple | None = None) -> SegmentStep:
        load = payload if payload is not None else self.active_load
        if load is not None:   # the planner keeps each move's torques within the drives' peaks
            requests = [replace(r, payload=load) for r in requests]
        traj = self.planner.plan(requests, q_start, t1=reduced)
        rate, accel = rate_limits(traj.qd, self.robot.limits.acceleration, self.robot.limits.jerk)
        caps = (speed_cap(traj, self.robot, False), speed_cap(traj, self.robot, True))
        if not approach:
            self.trajectories.append(traj)
        tools = np.stack([self.robot.flange2tcp if r.tool is None else np.asarray(r.tool, dtype=float)
                          for r in requests])
        files, file_index = _files(traj)
        return SegmentStep(np.asarray(traj.t - traj.t[0], dtype=float), np.asarray(traj.q, dtype=float),
                           _lines(traj), rate, accel, caps, approach, payload, supervision,
                           tools, np.minimum(np.asarray(traj.move, dtype=int), len(tools) - 1),
                           files, file_index, self.retract)

    def prepare(self, inputs: tuple, timed_out: bool, reduced: bool, step_mode: bool) -> tuple[list, bool]:
        """The next steps: motions up to the next non-motion action (one instruction in step
        mode), planned; and whether the program has ended after them."""
        motions = []
        action = None
        io = IOState(inputs=tuple(inputs), timed_out=timed_out)
        while len(motions) < MAX_BATCH:
            if self._pending is not None:
                action, self._pending = self._pending, None
            else:
                action = self.interp.next(io)
            io = IOState(inputs=tuple(inputs), timed_out=False)
            if action is None:
                break
            if isinstance(action, Motion):
                if motions and not (_same_load(action.payload, self.payload)
                                    and (action.supervision, action.retract) == (self.supervision, self.retract)):
                    self._pending, action = action, None   # a new LOAD or SUPERVISION: a segment of its own
                    break
                self.payload, self.supervision, self.retract = action.payload, action.supervision, action.retract
                request = action.request
                if self.approach:
                    self.approach = False
                    seg = self.segment([approach_move(request)], self.q_end, reduced, approach=True,
                                       payload=self.payload, supervision=self.supervision)
                    self.q_end = seg.q[-1]
                    return [seg], False
                motions.append(request)
                action = None
                if step_mode:
                    break
                continue
            break
        steps: list = []
        if motions:
            seg = self.segment(motions, self.q_end, reduced, payload=self.payload, supervision=self.supervision)
            self.q_end = seg.q[-1]
            steps.append(seg)
        if action is not None:
            steps.append(action)
        return steps, not steps and self.interp.finished

    def plan_approach(self, q_now: np.ndarray, q_path: np.ndarray, reduced: bool) -> SegmentStep | None:
        """After a stop off the path (fault, E-stop): a slow joint move from ``q_now`` back to
        ``q_path``, or None when the robot is still on it."""
        if np.max(np.abs(np.asarray(q_now) - q_path)) <= RESUME_TOLERANCE:
            return None
        return self.segment([MoveJ(target=JointTarget(np.array(q_path)), velocity=APPROACH_VELOCITY)],
                            np.asarray(q_now, dtype=float), reduced, approach=True, payload=self.payload,
                            supervision=self.supervision)
