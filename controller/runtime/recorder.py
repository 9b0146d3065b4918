"""What the cabinet measured, cycle by cycle: for ``controller run``'s summary, tests, benchmarks.

Off by default; :meth:`Recorder.start` keeps, per cycle, the controller time, the setpoint sent,
the drives' actual positions and following errors, the state and the program line. Arrays come
out through :meth:`Recorder.arrays`. The peak following error per axis is kept always (cheap),
over the cycles in which the robot was under motion control.
"""

from __future__ import annotations

import numpy as np

from controller.runtime.states import State

_MOVING = (State.RUNNING, State.HELD, State.JOGGING)


class Recorder:
    def __init__(self) -> None:
        self.active = False
        self.max_following_error = np.zeros(6)
        self._rows: list[tuple] = []

    def start(self) -> None:
        """Start (or restart) keeping every cycle."""
        self._rows = []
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
