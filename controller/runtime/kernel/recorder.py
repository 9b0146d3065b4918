"""What the cabinet measured, cycle by cycle: for ``controller run``'s summary, tests, benchmarks.

Off by default; :meth:`Recorder.start` keeps, per cycle, the controller time, the setpoint sent,
the drives' actual positions and following errors, the state, the program line and which planned
sample the program was executing (so the measured path can be taken with the tool that sample was
planned with: :meth:`Recorder.measured_tcp`). Arrays come out through :meth:`Recorder.arrays`.
The peak following error per axis is kept always (cheap), over the cycles in which the robot was
under motion control.
"""

from __future__ import annotations

import numpy as np

from controller.runtime.kernel.run_state import Segment
from controller.runtime.kernel.states import State

_MOVING = (State.RUNNING, State.HELD, State.JOGGING)


def _executed_sample(run):
    """(segment, sample index) of the program segment the run executes now, or None (not in a
    planned program motion: a dwell, a wait, an approach move back to the path)."""
    if run is None or not isinstance(run.current, Segment):
        return None
    seg = run.current
    t = seg.step.t
    if seg.executor is None or seg.approach or not len(t):
        return None
    k = int(np.searchsorted(t, seg.executor.tau, side="right")) - 1
    return seg, min(max(k, 0), len(t) - 1)


class Recorder:
    def __init__(self) -> None:
        self.active = False
        self.max_following_error = np.zeros(6)
        self._rows: list[tuple] = []
        self._samples: list[tuple[int, int] | None] = []   # (program segment number, sample)
        self._segments: list = []                          # the program segments, in order

    def start(self) -> None:
        """Start (or restart) keeping every cycle."""
        self._rows = []
        self._samples = []
        self._segments = []
        self.max_following_error = np.zeros(6)
        self.active = True

    def stop(self) -> None:
        self.active = False

    def record(self, controller, fb) -> None:
        state = controller.machine.state
        if state in _MOVING:
            np.maximum(self.max_following_error, np.abs(fb.following_error), out=self.max_following_error)
        if self.active:
            run = controller.run
            line = run.line if run is not None else 0
            self._rows.append((fb.time, np.array(fb.target, dtype=float), np.array(fb.position, dtype=float),
                               np.array(fb.velocity, dtype=float), np.array(fb.torque, dtype=float),
                               state.value, line))
            self._samples.append(self._number(_executed_sample(run)))

    def _number(self, sample) -> tuple[int, int] | None:
        """(n, k): the executed segment as the n-th program segment of the run (the order the
        service side planned them in: ``trajectories[n]``), and its sample ``k``."""
        if sample is None:
            return None
        seg, k = sample
        for n in range(len(self._segments) - 1, -1, -1):   # a resumed segment is one seen before
            if self._segments[n] is seg:
                return n, k
        self._segments.append(seg)
        return len(self._segments) - 1, k

    def __len__(self) -> int:
        return len(self._rows)

    def arrays(self) -> dict:
        """``time`` (N,), ``target``, ``position``, ``velocity``, ``torque`` (N, 6) [s, rad, rad/s,
        N m at the motors: what the drives report],
        ``state`` (N,) str, ``line`` (N,) int, ``segment`` and ``sample`` (N,) int: the program
        segment executed (its number in the run, -1 outside one) and its sample."""
        if not self._rows:
            z = np.zeros((0, 6))
            e = np.zeros(0, dtype=int)
            return {"time": np.zeros(0), "target": z, "position": z, "velocity": z, "torque": z,
                    "state": np.zeros(0, dtype=object), "line": e, "segment": e, "sample": e}
        t, target, pos, vel, torque, state, line = zip(*self._rows)
        picks = np.array([s if s is not None else (-1, 0) for s in self._samples], dtype=int).reshape(-1, 2)
        return {"time": np.array(t), "target": np.stack(target), "position": np.stack(pos),
                "velocity": np.stack(vel), "torque": np.stack(torque),
                "state": np.array(state, dtype=object), "line": np.array(line),
                "segment": picks[:, 0], "sample": picks[:, 1]}

    def tools(self, robot, trajectories) -> np.ndarray:
        """The flange2tcp (N, 4, 4) [m] active at each recorded cycle (see :func:`cycle_tools`)."""
        a = self.arrays()
        return cycle_tools(robot, trajectories, a["segment"], a["sample"])

    def measured_tcp(self, robot, trajectories, mask: np.ndarray | None = None) -> np.ndarray:
        """world2tcp (M, 4, 4) [m] of the drives' actual positions under the tool active at each
        recorded cycle; ``mask`` (N,) bool selects cycles (see :func:`measured_tcp`)."""
        return measured_tcp(robot, trajectories, self.arrays(), mask)


def cycle_tools(robot, trajectories, segment: np.ndarray, sample: np.ndarray) -> np.ndarray:
    """The flange2tcp (N, 4, 4) [m] active at each recorded cycle.

    ``trajectories`` are the run's planned program segments in order (the planner's Trajectory
    objects: ``VirtualController.trajectories``); ``segment``/``sample`` (N,) from
    :meth:`Recorder.arrays`. The tool of a cycle is the one its executed sample was planned with
    (the program's TOOL there: ``inv(fk_flange(q_plan)) @ tcp_plan``); cycles outside a program
    motion keep the tool of the motion before them, and those before the first motion (a run
    whose first steps are still being planned, on the realtime clock) take the first motion's:
    the robot stands at the start of the planned path. Without any motion: the robot file's tool.
    """
    segment, sample = np.asarray(segment, dtype=int), np.asarray(sample, dtype=int)
    n = len(segment)
    tools = np.broadcast_to(robot.flange2tcp, (n, 4, 4)).copy()
    rows = np.flatnonzero((segment >= 0) & (segment < len(trajectories)))
    if len(rows):
        picks = [(int(segment[i]), int(sample[i])) for i in rows]
        q = np.stack([trajectories[m].q[min(k, len(trajectories[m]) - 1)] for m, k in picks])
        tcp = np.stack([trajectories[m].tcp[min(k, len(trajectories[m]) - 1)] for m, k in picks])
        flange = robot.fk(q, np.eye(4)).reshape(-1, 4, 4)
        planned = np.linalg.inv(flange) @ tcp
        index = np.full(n, -1)
        index[rows] = np.arange(len(rows))
        index = np.maximum.accumulate(index)          # forward fill between motions
        tools[:] = planned[np.maximum(index, 0)]      # before the first motion: its tool
    return tools


def measured_tcp(robot, trajectories, arrays: dict, mask: np.ndarray | None = None) -> np.ndarray:
    """world2tcp (M, 4, 4) [m]: FK of ``arrays["position"]`` (a :meth:`Recorder.arrays` result)
    under each cycle's tool (:func:`cycle_tools`); ``mask`` (N,) bool selects cycles."""
    position = np.asarray(arrays["position"], dtype=float).reshape(-1, 6)
    tools = cycle_tools(robot, trajectories, arrays["segment"], arrays["sample"])
    if mask is not None:
        position, tools = position[mask], tools[mask]
    if not len(position):
        return np.zeros((0, 4, 4))
    return robot.fk(position, np.eye(4)).reshape(-1, 4, 4) @ tools
