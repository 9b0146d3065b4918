"""The motion supervisor: the one owner of the commanded setpoint, the run and the hold reason.

Every period it decides who commands the joints — a continuous jog, an incremental jog's
trajectory, the program run, or nobody (stand still) — and returns the next setpoint. Stops
are ramps of the active mover (a jog slows down, a program holds on its path); a safety stop by
the drives (:meth:`interrupt`) drops the jog and marks the run interrupted, and while the drives
are off the setpoint follows the actual position so that nothing jumps when they come back.

It alone writes ``q_cmd`` / ``q_prev``, the program run (``run``), the selected program's name,
the hold reason and the operator message: the safety monitor says what must happen, the kernel
asks the supervisor to do it (:meth:`replace_setpoint`, :meth:`interrupt`, :meth:`stop_motion`).
The alarms it finds (a jog stopped at a limit, a program's error) it returns from :meth:`step`
for the kernel, the alarm list's one owner, to raise.
Its commands are methods (:class:`~controller.runtime.kernel.jog_commands.JogCommands`,
:class:`~controller.runtime.kernel.program_commands.ProgramCommands`), named in the command table.
"""

from __future__ import annotations

import numpy as np

from controller.runtime.kernel import alarm_list as codes
from controller.runtime.kernel.alarm_list import AlarmNote
from controller.runtime.kernel.executor import TrajectoryExecutor
from controller.runtime.kernel.jog import ContinuousJog
from controller.runtime.kernel.jog_commands import JogCommands
from controller.runtime.kernel.program_commands import ProgramCommands
from controller.runtime.kernel.run_state import KernelRun, RunState
from controller.runtime.kernel.states import State


class MotionSupervisor(JogCommands, ProgramCommands):
    """Who moves the robot, and the setpoint that results (``q_cmd``, ``q_prev`` [rad]).

    Parameters
    ----------
    kernel : the MotionKernel it serves (read: its state machine, mode, switches, clock).
    q_start : (6,) [rad] where the axes are at boot.
    """

    def __init__(self, kernel, q_start: np.ndarray):
        self.kernel = kernel
        self.q_cmd = np.array(q_start, dtype=float)
        self.q_prev = self.q_cmd.copy()
        self.jog: ContinuousJog | TrajectoryExecutor | None = None
        self.jog_halting = False
        self.run: KernelRun | None = None
        self.program_name: str | None = None
        self.hold_reason: str | None = None
        self.last_message: str | None = None
        self._next_run_id = 1

    def hold_actual(self, position: np.ndarray) -> None:
        """Drives off: the setpoint is where the axes are (no jump when they come back)."""
        self.q_cmd = np.array(position, dtype=float)
        self.q_prev = self.q_cmd.copy()

    def replace_setpoint(self, q: np.ndarray) -> None:
        """The safety monitor refused this period's setpoint: ``q`` (6,) [rad] goes out instead."""
        self.q_cmd = q

    def clear_message(self) -> None:
        self.last_message = None

    # --- the cycle ------------------------------------------------------------------------

    def step(self, now: float, dt: float) -> tuple[np.ndarray, tuple[AlarmNote, ...]]:
        """The next setpoint (also moves ``q_cmd`` to it), and the alarms for the kernel to
        raise (a jog stopped at a limit, a program ended by an error; usually none)."""
        k = self.kernel
        state = k.machine.state
        q = self.q_cmd
        notes: tuple[AlarmNote, ...] = ()
        if state == State.JOGGING and self.jog is not None:
            q, notes = self._jog_step(now, dt)
        elif state in (State.RUNNING, State.HELD) and self.run is not None:
            q_run = self.run.tick(dt, k.override)
            if k.cycles.running:
                k.cycles.tick(dt, self.run.file, self.run.line,
                              held=self.run.holding or state == State.HELD)
            notes = self._after_run_tick()
            if q_run is not None:
                q = q_run
        self.q_prev, self.q_cmd = self.q_cmd, q
        return q, notes

    def _jog_step(self, now: float, dt: float) -> tuple[np.ndarray, tuple[AlarmNote, ...]]:
        jog = self.jog
        if isinstance(jog, ContinuousJog):
            q = jog.step(now, dt)
            notes: tuple[AlarmNote, ...] = ()
            if jog.finished:
                if jog.message:
                    self.last_message = jog.message
                    notes = (AlarmNote(jog.alarm_code or codes.JOG_JOINT_LIMIT, jog.message, now, severity="info"),)
                self.jog = None
                self._jog_ended("jog stopped")
            return q, notes
        halting = self.jog_halting
        q = jog.step(dt, 0.0 if halting else 1.0)
        if jog.done or (halting and jog.stopped):
            self.jog = None
            self.jog_halting = False
            self._jog_ended("incremental jog done" if jog.done else "incremental jog stopped")
        return q, ()

    def _jog_ended(self, why: str) -> None:
        """A jog came to rest: back to the program it interrupted (held, off its path), else idle."""
        if self.run_active:
            self.hold_reason = "jogged off the path (continue returns)"
            self.kernel.machine.go(State.HELD, why)
        else:
            self.kernel.machine.go(State.IDLE, why)

    def _after_run_tick(self) -> tuple[AlarmNote, ...]:
        """Program bookkeeping after the run ticked (the state changes it implies); the alarm
        for the kernel to raise when the program ended with an error."""
        k, run = self.kernel, self.run
        if run.error is not None and run.state != RunState.ERROR and run.current is None:
            note = AlarmNote(codes.PROGRAM_ERROR, f"{self.program_name}: {run.error}", k.time, severity="warning")
            self.last_message = run.error
            run.state = RunState.ERROR
            k.cycles.abort()
            k.machine.go(State.IDLE, f"program {self.program_name} ended with an error")
            return (note,)
        if run.state == RunState.STOPPING and run.current is None and not run.moving:
            run.state = RunState.STOPPED
            k.cycles.abort()
            k.machine.go(State.IDLE, "program stopped")
        elif run.finished and not run.state.ended and run.state != RunState.HELD:
            run.state = RunState.DONE
            k.cycles.finish()
            k.machine.go(State.IDLE, f"program {self.program_name} ended")
        elif run.state == RunState.STEPPING and run.step_done and k.machine.state == State.RUNNING:
            run.state = RunState.HELD
            k.machine.go(State.HELD, f"step done (next: line {run.line})")
        return ()

    # --- stops ------------------------------------------------------------------------------

    def stop_motion(self, why: str) -> None:
        """A controlled stop on the path: a program holds, a jog slows down and stops."""
        k = self.kernel
        state = k.machine.state
        if state == State.RUNNING and self.run is not None:
            if self.run.state == RunState.STOPPING:
                return          # already stopping on the path: the run ends stopped, not held
            self.run.hold()
            self.hold_reason = why
            k.machine.go(State.HELD, why)
        elif state == State.JOGGING and self.jog is not None:
            self._ramp_jog_down()

    def _ramp_jog_down(self) -> None:
        if isinstance(self.jog, ContinuousJog):
            self.jog.stop()
        elif self.jog is not None:
            self.jog_halting = True

    def interrupt(self, why: str) -> None:
        """The drives stop the robot, not the path (a fault, the E-stop: ``why``): drop the jog,
        remember where to resume."""
        self.jog = None
        self.jog_halting = False
        if self.run is not None:
            self.run.interrupt()
            self.kernel.cycles.abort()        # a fault or an E-stop ends the cycle
        self.hold_reason = why

    def drop_interrupted_run(self) -> None:
        """``stop`` while the drives are off: the interrupted program is dropped."""
        if self.run is not None:
            self.run.state = RunState.STOPPED
            self.kernel.cycles.abort()

    @property
    def run_active(self) -> bool:
        """A run that has not ended (running, stepping, held, stopping or interrupted)."""
        return self.run is not None and not self.run.state.ended

    @property
    def program_state(self) -> str:
        if self.run is not None:
            return self.run.state.value
        return "ready" if self.program_name else "none"
