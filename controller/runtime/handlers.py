"""The command handlers of :class:`~controller.runtime.controller.VirtualController`.

One method ``cmd_<name>(session, **args)`` per command of docs/api.md. Arguments arrive already
validated (``api.validate``) and the controller's lock is held, except for handlers marked
``@unlocked``: those do their slow part (an interpreter, an incremental jog's IK, a way back to
the path) outside it and take the lock around their checks and state changes. A handler either
changes state and returns the reply's data, or raises a :class:`~controller.errors.ControllerError`
whose text is the reply's error, having changed nothing.
"""

from __future__ import annotations

import math

import numpy as np

from controller.errors import CommandError, JogError, ProgramError, TransitionError
from controller.language import Interpreter
from controller.runtime import alarms as codes
from controller.runtime.executor import TrajectoryExecutor, rate_limits
from controller.runtime.jog import ContinuousJog, JogSpec, incremental_path
from controller.runtime.modes import EnablingState, Mode, ModeRules, check_motion_allowed
from controller.runtime.program import ProgramRun
from controller.runtime.program_files import ProgramFileHandlers, unlocked
from controller.runtime.states import State


class CommandHandlers(ProgramFileHandlers):
    """Mixin: the API commands (see the module docstring); program files in ``program_files.py``."""

    last_message: str | None = None
    last_trajectories: list = []

    # --- control ----------------------------------------------------------------------------

    def cmd_take_control(self, session, force: bool) -> dict:
        if self.control is not None and self.control is not session:
            if not force:
                raise CommandError(f"take_control: session {self.control.id} holds control; "
                                   "send force=true to take it over")
            previous = self.control
            self.control = None
            self._control_lost(f"session {session.id} took control from session {previous.id}")
        self.control = session
        self.log(f"session {session.id} has control")
        return {"session": session.id}

    def cmd_release_control(self, session, force: bool) -> dict:
        if self.control is not session:
            raise CommandError("release_control: this session does not hold control")
        self.control = None
        self._control_lost(f"session {session.id} released control")
        return {}

    def cmd_get_state(self, session) -> dict:
        return self.snapshot()

    @unlocked
    def cmd_get_robot(self, session) -> dict:
        from controller.motion.rotations import matrix_to_pose
        r = self.robot
        deg = 180.0 / math.pi

        def pose(T):
            p = matrix_to_pose(T)
            return [round(float(v) * 1e3, 6) for v in p[:3]] + [round(float(v) * deg, 6) for v in p[3:]]

        return {
            "name": r.name,
            "joints": [{"name": j.name, "min": round(j.lower * deg, 6), "max": round(j.upper * deg, 6),
                        "max_velocity": round(j.max_velocity * deg, 6)} for j in r.joints],
            "dh": [{"a": round(float(a) * 1e3, 6), "alpha": round(float(al) * deg, 6),
                    "d": round(float(d) * 1e3, 6), "offset": round(float(off) * deg, 6)}
                   for a, al, d, off in r.dh],
            "base": pose(r.world2base), "tool": pose(r.flange2tcp),
            "home": [round(float(v) * deg, 6) for v in r.home],
            "period": self.period,
        }

    def cmd_monitor_frames(self, session, on: bool) -> dict:
        session.monitor_frames = on
        self._update_frame_listener()
        return {}

    # --- drives -----------------------------------------------------------------------------

    def cmd_servo_on(self, session) -> dict:
        state = self.machine.state
        if state in (State.IDLE, State.HELD, State.JOGGING, State.RUNNING):
            return {}   # already on
        self.machine.require(State.SERVO_OFF, action="servo_on")
        if self.estop_pressed:
            raise TransitionError("servo_on: the E-stop is pressed: release it and reset first")
        fb = self._bus_call(self.master.enable)
        if fb is not None and hasattr(fb, "position"):
            self._take_feedback(fb)
        self.q_cmd = np.array(self.master.feedback.position, dtype=float)
        self.q_prev = self.q_cmd.copy()
        resumable = self.run is not None and not self.run.finished
        self.machine.go(State.HELD if resumable else State.IDLE, "servo on: drives enabled")
        return {}

    def cmd_servo_off(self, session) -> dict:
        if self.machine.state == State.SERVO_OFF:
            return {}
        self.machine.require(State.IDLE, State.HELD, action="servo_off")
        if self.run is not None and self.run.moving:
            raise TransitionError("servo_off: the robot is still stopping; wait until it stands")
        self._bus_call(self.master.disable)
        self.machine.go(State.SERVO_OFF, "servo off: drives disabled")
        return {}

    # --- mode, enabling switch, override ------------------------------------------------------

    def cmd_set_mode(self, session, mode: str) -> dict:
        new = Mode(mode)
        if new == self.mode:
            return {}
        self._stop_motion(f"mode changed from {self.mode} to {new}")
        self.mode = new
        if self.run is not None:
            self.run.set_reduced(ModeRules.of(new).reduced_speed)
        self.log(f"mode {new}")
        return {}

    def cmd_enabling(self, session, state: str) -> dict:
        new = EnablingState(state)
        was = self.enabling.state
        self.enabling.set(new, self.time)
        if new != EnablingState.ENABLED and was == EnablingState.ENABLED:
            self._enabling_dropped(f"enabling switch {new}")
        return {}

    def cmd_set_override(self, session, percent: float) -> dict:
        self.override = percent / 100.0
        return {}

    # --- jog --------------------------------------------------------------------------------

    def _jog_allowed(self, mode: str) -> None:
        state = self.machine.state
        if state not in (State.IDLE, State.JOGGING):
            self.machine.require(State.IDLE, action="jog")
        check_motion_allowed(self.mode, self.enabling.state, jog=True)
        if mode == "incremental" and state == State.JOGGING:
            raise JogError("jog: the robot is still jogging; wait until it stands")

    @unlocked
    def cmd_jog(self, session, frame, axis, direction, mode, step, speed) -> dict:
        spec = JogSpec.from_command(frame, axis, direction, speed)
        with self._lock:
            self._jog_allowed(mode)
            reduced = ModeRules.of(self.mode).reduced_speed
            q_start = self.q_cmd.copy()
            if mode == "continuous":
                state = self.machine.state
                if isinstance(self.jog, ContinuousJog) and state == State.JOGGING:
                    if self.jog.spec == spec and not self.jog.stopping:
                        self.jog.refresh(self.time)
                        return {}
                    raise JogError(f"jog: still stopping the {self.jog.spec.describe(self.robot)} jog; "
                                   "repeat the command once it stands")
                if state == State.JOGGING:
                    raise JogError("jog: an incremental jog is moving; wait for it to end or send jog_stop")
                self.jog = ContinuousJog(self.robot, spec, q_start, self.time, reduced)
                self.last_message = None
                self.machine.go(State.JOGGING, f"jog {spec.describe(self.robot)} (continuous)")
                return {}
        # incremental: plan the step outside the lock (IK per sample), then start it
        t, q = incremental_path(self.robot, spec, q_start, step, self.period, reduced)
        qd = np.gradient(q, self.period, axis=0) if len(q) > 1 else np.zeros_like(q)
        rate, accel = rate_limits(qd, self.robot.limits.acceleration, self.robot.limits.jerk)
        with self._lock:
            self._jog_allowed(mode)
            if not np.array_equal(self.q_cmd, q_start):
                raise JogError("jog: the robot moved while the step was planned; send it again")
            self.jog = TrajectoryExecutor(t, q, None, rate, accel, initial_rate=1.0)
            self.last_message = None
            self.machine.go(State.JOGGING, f"jog {spec.describe(self.robot)} by {step:g} (incremental)")
        return {}

    def cmd_jog_stop(self, session) -> dict:
        if self.machine.state == State.JOGGING:
            self._jog_stop("jog_stop")
        return {}

    def _jog_stop(self, why: str) -> None:
        if isinstance(self.jog, ContinuousJog):
            self.jog.stop()
        elif self.jog is not None:
            self._jog_halting = True

    def _jog_step(self, now: float, dt: float) -> np.ndarray:
        jog = self.jog
        if isinstance(jog, ContinuousJog):
            q = jog.step(now, dt)
            if jog.finished:
                if jog.message:
                    self.last_message = jog.message
                    self.alarms.raise_alarm(jog.alarm_code or codes.JOG_JOINT_LIMIT, jog.message, now,
                                            severity="info")
                self.jog = None
                self.machine.go(State.IDLE, "jog stopped")
            return q
        halting = self._jog_halting
        q = jog.step(dt, 0.0 if halting else 1.0)
        if jog.done or (halting and jog.stopped):
            self.jog = None
            self._jog_halting = False
            self.machine.go(State.IDLE, "incremental jog done" if jog.done else "incremental jog stopped")
        return q

    # --- program execution ------------------------------------------------------------------

    def _interpreter(self, program, from_line: int | None):
        """A fresh interpreter for ``program`` (checks it again: call outside the lock)."""
        if program is None:
            raise CommandError("no program loaded: send load_program first")
        try:
            return Interpreter(program, self.robot, self.library, start_line=from_line)
        except ProgramError as exc:
            raise CommandError(f"cannot start {self.program_name} at line {from_line}: {exc}") from None

    def _start_run(self, program, interp, step_mode: bool, from_line: int | None) -> None:
        if self.program is not program:
            raise TransitionError("run: another program was loaded meanwhile; send the command again")
        self.run = ProgramRun(interp, self.planning, self.robot, self.io, self.q_cmd,
                              ModeRules.of(self.mode).reduced_speed, self._submit,
                              step_mode=step_mode, approach=from_line is not None)

    @unlocked
    def cmd_run(self, session, from_line: int | None) -> dict:
        with self._lock:
            self.machine.require(State.IDLE, action="run")
            check_motion_allowed(self.mode, self.enabling.state, jog=False)
            program = self.program
        interp = self._interpreter(program, from_line)
        with self._lock:
            self.machine.require(State.IDLE, action="run")
            check_motion_allowed(self.mode, self.enabling.state, jog=False)
            self._start_run(program, interp, False, from_line)
            self.program_state = "running"
            where = f" from line {from_line}" if from_line else ""
            self.machine.go(State.RUNNING, f"run {self.program_name}{where}")
        return {}

    @unlocked
    def cmd_step(self, session) -> dict:
        with self._lock:
            self.machine.require(State.IDLE, State.HELD, action="step")
            check_motion_allowed(self.mode, self.enabling.state, jog=False)
            program, fresh = self.program, self.machine.state == State.IDLE
        interp = self._interpreter(program, None) if fresh else None
        approach = None if fresh else self._plan_resume()
        with self._lock:
            self.machine.require(State.IDLE if fresh else State.HELD, action="step")
            check_motion_allowed(self.mode, self.enabling.state, jog=False)
            if fresh:
                self._start_run(program, interp, True, None)
            else:
                self._resume(approach)
                self.run.step_mode = True
            self.run.step_done = False
            self.run.held = False
            self.program_state = "stepping"
            self.machine.go(State.RUNNING, f"step {self.program_name} line {self.run.line}")
        return {}

    def cmd_hold(self, session) -> dict:
        if self.machine.state == State.HELD:
            return {}
        self.machine.require(State.RUNNING, action="hold")
        self.run.held = True
        self.program_state = "held"
        self.machine.go(State.HELD, "hold")
        return {}

    def _plan_resume(self):
        """After a stop off the path: plan the way back (outside the lock); None if not needed."""
        with self._lock:
            run = self.run
            if run is None or not run.interrupted:
                return None
            q_now = np.asarray(self.feedback.position, dtype=float).copy()
        return (run, run.plan_approach(q_now))

    def _resume(self, approach) -> None:
        run = self.run
        if run.interrupted:
            if approach is None or approach[0] is not run:
                raise TransitionError("continue: the program changed meanwhile; send the command again")
            run.insert_approach(approach[1])
            run.interrupted = False

    @unlocked
    def cmd_continue(self, session) -> dict:
        with self._lock:
            self.machine.require(State.HELD, action="continue")
            check_motion_allowed(self.mode, self.enabling.state, jog=False)
        approach = self._plan_resume()
        with self._lock:
            self.machine.require(State.HELD, action="continue")
            check_motion_allowed(self.mode, self.enabling.state, jog=False)
            self._resume(approach)
            self.run.held = False
            self.run.step_mode = False
            self.run.step_done = False
            self.program_state = "running"
            self.machine.go(State.RUNNING, "continue")
        return {}

    def cmd_stop(self, session) -> dict:
        state = self.machine.state
        if state not in (State.RUNNING, State.HELD):
            if self.run is not None and state in (State.SERVO_OFF, State.FAULT, State.ESTOP):
                self.run = None            # an interrupted program is dropped
                self.program_state = "stopped"
                return {}
            self.machine.require(State.RUNNING, State.HELD, action="stop")
        self.run.aborting = True
        self.program_state = "stopping"
        self.log("stop: program aborted, stopping on the path")
        return {}

    def _after_run_tick(self) -> None:
        """Program bookkeeping after the loop ticked the run (state changes it implies)."""
        run = self.run
        state = self.machine.state
        if run.error is not None:
            err = run.error
            text = err.render() if hasattr(err, "render") else str(err)
            self.alarms.raise_alarm(codes.PROGRAM_ERROR, f"{self.program_name}: {text}", self.time,
                                    severity="warning")
            self.last_message = text
            self.program_state = "error"
            run.error = None
            run.finished = True
        if run.aborting and run.current is None and not run.moving:
            self.last_trajectories = run.trajectories
            self.run = None
            self.program_state = "stopped"
            self.machine.go(State.IDLE, "program stopped")
        elif run.finished and run.current is None:
            if self.program_state != "error":
                self.program_state = "done"
            self.machine.go(State.IDLE, f"program {self.program_name} ended")
        elif state == State.RUNNING and run.step_mode and run.step_done:
            run.held = True
            self.program_state = "held"
            self.machine.go(State.HELD, f"step done (next: line {run.line})")

    # --- E-stop, faults, alarms ---------------------------------------------------------------

    def cmd_estop(self, session, pressed: bool) -> dict:
        if pressed:
            self.estop_pressed = True
            if self.machine.state != State.ESTOP:
                self._interrupt_motion()
                self.alarms.raise_alarm(codes.ESTOP, "E-stop pressed: quick stop on every drive", self.time)
                self.machine.go(State.ESTOP, "E-stop pressed")     # from now on no setpoint moves
                self._bus_call(self.master.quick_stop)
        else:
            self.estop_pressed = False
            self.log("E-stop released: reset to clear it")
        return {}

    def cmd_reset(self, session) -> dict:
        state = self.machine.state
        if state == State.ESTOP and self.estop_pressed:
            raise TransitionError("reset: the E-stop is still pressed: release it first")
        if state in (State.FAULT, State.ESTOP):
            self.master.faults.clear()
            fb = self._bus_call(self.master.fault_reset)
            if fb is not None and hasattr(fb, "position"):
                self._take_feedback(fb)
            self._bus_call(self.master.disable)
            self.q_cmd = np.array(self.master.feedback.position, dtype=float)
            self.q_prev = self.q_cmd.copy()
            self._drain_master_alarms()   # what the stop itself caused is part of this reset
            self.alarms.reset(self.time)
            self.machine.go(State.SERVO_OFF, f"reset after {state}")
        else:
            self.alarms.reset(self.time)
        self.last_message = None
        return {}

    def _drain_master_alarms(self) -> None:
        import queue
        while True:
            try:
                a = self.master.alarms.get_nowait()
            except queue.Empty:
                return
            if a.code:
                self.alarms.raise_alarm(a.code, f"{a.meaning} ({a.source})", a.time, axis=a.axis)

    def cmd_ack_alarm(self, session, id: int) -> dict:
        try:
            self.alarms.acknowledge(id, self.time)
        except KeyError:
            raise CommandError(f"ack_alarm: no alarm with id {id}") from None
        return {}

    def cmd_set_input(self, session, index: int, value: bool) -> dict:
        self.io.set_input(index, value)
        return {}

    def cmd_inject_fault(self, session, axis: int, kind: str) -> dict:
        self.master.faults.inject(axis, kind)
        self.log(f"fault injected: {kind} on axis {axis}")
        return {}

    # --- frame monitor ----------------------------------------------------------------------

    def _update_frame_listener(self) -> None:
        want = any(s.monitor_frames for s in self.sessions)
        if want and self._frame_listener is None:
            import can

            controller = self

            class _Frames(can.Listener):
                def on_message_received(self, msg):
                    controller._frames.append({"t": round(msg.timestamp, 6), "id": msg.arbitration_id,
                                               "data": msg.data.hex(), "dir": "rx" if msg.is_rx else "tx"})

            self._frame_listener = _Frames()
            self.master.add_listener(self._frame_listener)
        elif not want and self._frame_listener is not None:
            self.master.remove_listener(self._frame_listener)
            self._frame_listener = None
