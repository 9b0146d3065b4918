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

from controller.runtime.states import State

_MOVING = (State.RUNNING, State.HELD, State.JOGGING)


def _planned_sample(run):
    """(trajectory, sample index) the program run executes now, or None (not in a motion)."""
    if run is None:
        return None
    seg = run.current
    traj, executor = getattr(seg, "traj", None), getattr(seg, "executor", None)
    if traj is None or executor is None or not len(traj):
        return None
    k = int(np.searchsorted(traj.t - traj.t[0], executor.tau, side="right")) - 1
    return traj, min(max(k, 0), len(traj) - 1)


class Recorder:
    def __init__(self) -> None:
        self.active = False
        self.max_following_error = np.zeros(6)
        self._rows: list[tuple] = []
        self._samples: list = []

    def start(self) -> None:
        """Start (or restart) keeping every cycle."""
        self._rows = []
        self._samples = []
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
                               np.array(fb.velocity, dtype=float), state.value, line))
            self._samples.append(_planned_sample(run))

    def __len__(self) -> int:
        return len(self._rows)

    def arrays(self) -> dict:
        """``time`` (N,), ``target``, ``position``, ``velocity`` (N, 6) [s, rad, rad/s],
        ``state`` (N,) str, ``line`` (N,) int."""
        if not self._rows:
            z = np.zeros((0, 6))
            return {"time": np.zeros(0), "target": z, "position": z, "velocity": z,
                    "state": np.zeros(0, dtype=object), "line": np.zeros(0, dtype=int)}
        t, target, pos, vel, state, line = zip(*self._rows)
        return {"time": np.array(t), "target": np.stack(target), "position": np.stack(pos),
                "velocity": np.stack(vel), "state": np.array(state, dtype=object), "line": np.array(line)}

    def tools(self, robot) -> np.ndarray:
        """The flange2tcp (N, 4, 4) [m] active at each recorded cycle.

        It is the tool the executed planned sample was planned with (the program's TOOL at that
        instruction: ``inv(fk_flange(q_plan)) @ tcp_plan``); cycles outside a motion keep the
        tool of the motion before them (the robot file's tool before the first).
        """
        n = len(self._rows)
        tools = np.broadcast_to(robot.flange2tcp, (n, 4, 4)).copy()
        rows = [i for i, s in enumerate(self._samples) if s is not None]
        if rows:
            q = np.stack([self._samples[i][0].q[self._samples[i][1]] for i in rows])
            tcp = np.stack([self._samples[i][0].tcp[self._samples[i][1]] for i in rows])
            flange = robot.fk(q, np.eye(4)).reshape(-1, 4, 4)
            planned = np.linalg.inv(flange) @ tcp
            index = np.full(n, -1)
            index[rows] = np.arange(len(rows))
            index = np.maximum.accumulate(index)          # forward fill between motions
            have = index >= 0
            tools[have] = planned[index[have]]
        return tools

    def measured_tcp(self, robot, mask: np.ndarray | None = None) -> np.ndarray:
        """world2tcp (M, 4, 4) [m] of the drives' actual positions under the tool active at each
        recorded cycle (see :meth:`tools`); ``mask`` (N,) bool selects cycles."""
        if not self._rows:
            return np.zeros((0, 4, 4))
        position = self.arrays()["position"]
        tools = self.tools(robot)
        if mask is not None:
            position, tools = position[mask], tools[mask]
        if not len(position):
            return np.zeros((0, 4, 4))
        return robot.fk(position, np.eye(4)).reshape(-1, 4, 4) @ tools
