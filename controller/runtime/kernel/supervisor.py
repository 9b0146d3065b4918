"""The motion supervisor: the one owner of the commanded setpoint ``q_cmd``.

Every period it decides who commands the joints — a continuous jog, an incremental jog's
trajectory, the program run, or nobody (stand still) — and returns the next setpoint. Stops
are ramps of the active mover (a jog slows down, a program holds on its path); a safety stop by
the drives (:meth:`interrupt`) drops the jog and marks the run interrupted, and while the drives
are off the setpoint follows the actual position so that nothing jumps when they come back.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from controller.runtime.kernel import alarm_list as codes
from controller.runtime.kernel.executor import TrajectoryExecutor
from controller.runtime.kernel.jog import ContinuousJog
from controller.runtime.kernel.run_state import KernelRun, RunState
from controller.runtime.kernel.states import State

if TYPE_CHECKING:
    from controller.runtime.kernel.motion_kernel import MotionKernel


class MotionSupervisor:
    """Who moves the robot, and the setpoint that results (``q_cmd``, ``q_prev`` [rad])."""

    def __init__(self, kernel: "MotionKernel", q_start: np.ndarray):
        self.kernel = kernel
        self.q_cmd = np.array(q_start, dtype=float)
        self.q_prev = self.q_cmd.copy()
        self.jog: ContinuousJog | TrajectoryExecutor | None = None
        self.jog_halting = False
        self.run: KernelRun | None = None

    def hold_actual(self, position: np.ndarray) -> None:
        """Drives off: the setpoint is where the axes are (no jump when they come back)."""
        self.q_cmd = np.array(position, dtype=float)
        self.q_prev = self.q_cmd.copy()

    # --- the cycle ------------------------------------------------------------------------

    def step(self, now: float, dt: float) -> np.ndarray:
        """The next setpoint; also moves ``q_cmd`` to it."""
        k = self.kernel
        state = k.machine.state
        q = self.q_cmd
        if state == State.JOGGING and self.jog is not None:
            q = self._jog_step(now, dt)
        elif state in (State.RUNNING, State.HELD) and self.run is not None:
            q_run = self.run.tick(dt, k.override)
            if k.cycles.running:
                k.cycles.tick(dt, k.program_name or "", self.run.line,
                              held=self.run.holding or state == State.HELD)
            self._after_run_tick()
            if q_run is not None:
                q = q_run
        self.q_prev, self.q_cmd = self.q_cmd, q
        return q

    def _jog_step(self, now: float, dt: float) -> np.ndarray:
        k = self.kernel
        jog = self.jog
        if isinstance(jog, ContinuousJog):
            q = jog.step(now, dt)
            if jog.finished:
                if jog.message:
                    k.last_message = jog.message
                    k.alarms.raise_alarm(jog.alarm_code or codes.JOG_JOINT_LIMIT, jog.message, now, severity="info")
                self.jog = None
                self._jog_ended("jog stopped")
            return q
        halting = self.jog_halting
        q = jog.step(dt, 0.0 if halting else 1.0)
        if jog.done or (halting and jog.stopped):
            self.jog = None
            self.jog_halting = False
            self._jog_ended("incremental jog done" if jog.done else "incremental jog stopped")
        return q

    def _jog_ended(self, why: str) -> None:
        """A jog came to rest: back to the program it interrupted (held, off its path), else idle."""
        if self.run_active:
            self.kernel.hold_reason = "jogged off the path (continue returns)"
            self.kernel.machine.go(State.HELD, why)
        else:
            self.kernel.machine.go(State.IDLE, why)

    def leave_path_to_jog(self) -> None:
        """A jog starts from a held program: the program stays, off its path from now on
        (continue first returns to where it was held, as after a fault); its cycle time ends."""
        k = self.kernel
        self.run.interrupt()
        k.cycles.abort()
        k.log(f"jog from the held program {k.program_name}: continue returns to its path first")

    def _after_run_tick(self) -> None:
        """Program bookkeeping after the run ticked (the state changes it implies)."""
        k, run = self.kernel, self.run
        if run.error is not None and run.state != RunState.ERROR and run.current is None:
            k.alarms.raise_alarm(codes.PROGRAM_ERROR, f"{k.program_name}: {run.error}", k.time, severity="warning")
            k.last_message = run.error
            run.state = RunState.ERROR
            k.cycles.abort()
            k.machine.go(State.IDLE, f"program {k.program_name} ended with an error")
            return
        if run.state == RunState.STOPPING and run.current is None and not run.moving:
            run.state = RunState.STOPPED
            k.cycles.abort()
            k.machine.go(State.IDLE, "program stopped")
        elif run.finished and not run.state.ended and run.state != RunState.HELD:
            run.state = RunState.DONE
            k.cycles.finish()
            k.machine.go(State.IDLE, f"program {k.program_name} ended")
        elif run.state == RunState.STEPPING and run.step_done and k.machine.state == State.RUNNING:
            run.state = RunState.HELD
            k.machine.go(State.HELD, f"step done (next: line {run.line})")

    # --- stops ------------------------------------------------------------------------------

    def stop(self, why: str) -> None:
        """A controlled stop on the path: a program holds, a jog slows down and stops."""
        k = self.kernel
        state = k.machine.state
        if state == State.RUNNING and self.run is not None:
            if self.run.state == RunState.STOPPING:
                return          # already stopping on the path: the run ends stopped, not held
            self.run.hold()
            k.hold_reason = why
            k.machine.go(State.HELD, why)
        elif state == State.JOGGING and self.jog is not None:
            self.stop_jog()

    def stop_jog(self) -> None:
        if isinstance(self.jog, ContinuousJog):
            self.jog.stop()
        elif self.jog is not None:
            self.jog_halting = True

    def interrupt(self) -> None:
        """The drives stop the robot, not the path: drop the jog, remember where to resume."""
        self.jog = None
        self.jog_halting = False
        if self.run is not None:
            self.run.interrupt()
            self.kernel.cycles.abort()        # a fault or an E-stop ends the cycle

    @property
    def run_active(self) -> bool:
        """A run that has not ended (running, stepping, held, stopping or interrupted)."""
        return self.run is not None and not self.run.state.ended
