"""The motion kernel: the cyclic task of the cabinet, and nothing else.

Every interpolation period :meth:`MotionKernel.cycle` does:

1. the enabling switch's watchdog, the simulated cell's inputs (``io.tick``);
2. the next setpoint from the :class:`~controller.runtime.kernel.supervisor.MotionSupervisor` (jog,
   program, stand still), checked by the :class:`~controller.runtime.kernel.safety.SafetyMonitor`;
3. the setpoint's model torque (inverse dynamics with the run's LOAD, and friction:
   :class:`~controller.robot.feedforward.SetpointTorque`), and ``master.cycle(setpoint,
   torque)``: one SYNC (the torque as each drive's feed-forward 0x60B2), the drives' feedback;
4. supervision of the answer, the recorder, and the raw state every 1/20 s (the port renders
   it into the snapshot, outside the cyclic task).

Commands arrive between cycles (:meth:`handle`): each is a method of the part that owns what it
changes (this kernel: drives, mode, switches, I/O, load, alarms; the supervisor: jogs and
programs; :class:`~controller.runtime.kernel.observation.Observation`: what it tells), bound
from the command table (:mod:`controller.runtime.wire.registry`). Events leave through
``sink(kind, data)``. The kernel never reads files, parses programs,
plans or talks to sockets: on the realtime clock it runs in a process of its own
(:mod:`controller.runtime.service.kernel_port`), so no other work of the cabinet can delay a cycle; on the
lockstep clock the same code runs in the caller's process, deterministic.
"""

from __future__ import annotations

import math
import secrets
import time as _time
from typing import Callable

import numpy as np

from controller.errors import CommandError, TransitionError
from controller.robot.dynamics import Payload
from controller.robot.feedforward import SetpointTorque
from controller.runtime.kernel import alarm_list as codes
from controller.runtime.kernel.alarm_list import Alarm, AlarmList
from controller.runtime.kernel.collision import CollisionMonitor
from controller.runtime.kernel.collision_desk import CollisionDesk
from controller.runtime.kernel.cycle_times import CycleTimer
from controller.runtime.kernel.digital_io import VirtualIO
from controller.runtime.kernel.drive_bus import DriveBus
from controller.runtime.kernel.observation import Observation
from controller.runtime.kernel.operating_modes import EnablingState, EnablingSwitch, Mode, ModeRules
from controller.runtime.kernel.run_state import Segment
from controller.runtime.kernel.safety import SafetyMonitor, Verdict
from controller.runtime.kernel.state_capture import capture_state
from controller.runtime.kernel.states import State, StateMachine, Transition
from controller.runtime.kernel.supervisor import MotionSupervisor
from controller.runtime.wire.registry import handlers

#: [s] servo_on's wait for the holding brakes to open (assumed: the drives' 0.1 s release time
#: and a margin; a real cell would take its drives' brake parameters).
BRAKE_RELEASE_WAIT = 0.12
#: The states in which a fault changes nothing more (already stopped, or not yet up).
_STOPPED = (State.FAULT, State.ESTOP, State.BOOTING)
#: The states in which the setpoint follows the actual position (the drives are off).
_DRIVES_OFF = (State.SERVO_OFF, State.FAULT, State.ESTOP, State.BOOTING)


class MotionKernel:
    """The realtime side of the cabinet (see the module docstring).

    Parameters
    ----------
    robot : RobotModel
    cell : a :class:`controller.cell.Cell` (the master on its bus; ``faults`` where simulated).
    sink : ``sink(kind, data)`` receives every event (state, log, alarm, frames, need_steps).
    alarm_log : file the alarms are appended to, or None.
    io : the cell's VirtualIO (with its simulated peripherals, if any).
    """

    def __init__(self, robot, cell, sink: Callable[[str, object], None], alarm_log=None,
                 io: VirtualIO | None = None):
        self.robot = robot
        self.cell = cell
        #: The drives, through the hardware seam (:class:`~controller.runtime.kernel.drive_bus.DriveBus`)
        self.master: DriveBus = cell.master
        self.period = float(cell.period)
        self._sink = sink
        self.io = io if io is not None else VirtualIO()
        self.alarms = AlarmList(alarm_log, on_alarm=self._on_alarm)
        self.machine = StateMachine(lambda: self.time, self._on_transition)
        self.mode = Mode.T1
        self.override = 1.0
        self.enabling = EnablingSwitch()
        self.enabling_reason: str | None = None
        self.estop_pressed = False
        self.cycles = CycleTimer()        # cycle times of the programs run (fed every period)
        self.control_id: int | None = None
        #: Changes with every start of the kernel: a client sees a restart of the cabinet by it
        self.boot_id = secrets.token_hex(4)
        self.time = 0.0
        self.feedback = None
        self.observation = Observation(self)
        fb = self.master.cycle(np.zeros(6))   # disabled axes hold their actual position
        self._take_feedback(fb)
        #: The model torque of each setpoint [N m at the joints], sent as torque feed-forward
        self.feedforward = SetpointTorque(robot, self.period)
        self.model_torque = np.zeros(6)
        #: Send the model torque to the drives (0x60B2); off, it is still computed and supervised
        self.send_feedforward = True
        self.feedforward.reset(fb.position)
        #: Motion supervision (measured vs model torque); None where the drives' torque cannot
        #: mean anything: the inertia-only emulation has no gravity, friction or payload.
        physical = cell.physical
        self.collision = CollisionMonitor(robot) if physical else None
        #: Collision commands, the active tool, the sections in force (``collision`` owner)
        self.collision_desk = CollisionDesk(self)
        #: Whether the model torque is worth its cost each cycle: drives that feel the arm use
        #: it (a real bus, the dynamics plant); the inertia-only emulation ignores 0x60B2.
        self.physical = physical
        #: After enabling, the drives hold while their holding brakes open: servo_on waits this
        #: long [s] before anything moves (the inertia-only emulation has no brakes)
        self.brake_release_wait = BRAKE_RELEASE_WAIT if physical else 0.0
        self.supervisor = MotionSupervisor(self, fb.position)
        self.safety = SafetyMonitor(self)
        self._handlers = handlers("kernel", {"kernel": self, "supervisor": self.supervisor,
                                             "observation": self.observation, "collision": self.collision_desk})
        self.machine.go(State.SERVO_OFF, f"booted: {len(fb.state)} drives configured (CSP, {self.period * 1e3:g} ms)")

    # --- events -----------------------------------------------------------------------------

    def emit(self, kind: str, data) -> None:
        self._sink(kind, data)

    def log(self, text: str) -> None:
        """A line for every session's log (not a state change)."""
        self.emit("log", {"time": round(self.time, 4), "wall": _time.time(), "text": text})

    def _on_transition(self, tr: Transition) -> None:
        self.emit("log", {"time": round(tr.time, 4), "wall": _time.time(), "text": tr.text()})

    def _on_alarm(self, alarm: Alarm) -> None:
        data = alarm.as_dict()
        data["wall"] = _time.time()
        self.emit("alarm", data)

    def raw_state(self) -> dict:
        """The raw state the ``state`` event carries (:func:`~controller.runtime.kernel.state_capture.capture_state`):
        the port renders it outside the cyclic task."""
        return capture_state(self)

    @property
    def reduced_speed(self) -> bool:
        """Whether the mode caps speeds (T1)."""
        return ModeRules.of(self.mode).reduced_speed

    @property
    def run(self):
        """The program run (KernelRun) or None."""
        return self.supervisor.run

    # --- the cycle --------------------------------------------------------------------------

    def cycle(self) -> None:
        """One interpolation period (see the module docstring)."""
        now = self.time
        self.poll_enabling(now)
        self.io.tick(now)
        sup = self.supervisor
        q_send, notes = sup.step(now, self.period)
        for note in notes:
            self.alarms.raise_note(note)
        q_send = self.collision_desk.retract.cycle(q_send, self.feedback)   # after a collision stop
        verdict = self.safety.check_setpoint(q_send, sup.q_prev)
        if verdict is not None:
            if verdict.setpoint is not None:
                q_send = verdict.setpoint
            self.carry_out(verdict)
        ff = self.feedforward
        run = sup.run
        segment = run.current if run is not None and isinstance(run.current, Segment) else None
        if segment is not None and segment.payload is not None:
            ff.set_payload(segment.payload)             # a LOAD stays the active load after the run
        self.collision_desk.follow(segment, run)        # its TOOL and SUPERVISION
        if self.feedback is not None and not self.feedback.enabled:
            ff.reset(q_send)                          # no torque history across a servo off
            tau = None
        elif self.physical:
            self.model_torque = ff.torque(q_send)
            tau = ff.offset                           # (a new LOAD blended in)
        else:
            tau = None                                # the inertia-only emulation ignores it
        fb = self.master.cycle(q_send, tau if self.send_feedforward else None)
        self._take_feedback(fb)
        self._supervise(fb)
        self.observation.after_cycle(fb)

    def _supervise(self, fb) -> None:
        """The safety monitor's findings on the drives' answer, carried out one by one."""
        safety = self.safety          # each verdict carried out before the next check looks
        verdict = safety.drain_master_alarms(stop=True)
        if verdict is not None:
            self.carry_out(verdict)
        verdict = safety.check_drives(fb)
        if verdict is not None:
            self.carry_out(verdict)
        verdict = safety.supervise_torque(fb, self.feedforward.supervised(fb.velocity))
        if verdict is not None:
            self.carry_out(verdict)
        verdict = safety.count_late(fb)
        if verdict is not None:
            self.carry_out(verdict)
        if self.machine.state in _DRIVES_OFF:
            self.supervisor.hold_actual(fb.position)

    def carry_out(self, verdict: Verdict) -> None:
        """Do what the safety monitor found must happen: its alarms raised (the kernel alone
        writes the alarm list); the safe setpoint instead of the one checked; a fault stop
        (quick stop on every drive, the program interrupted)."""
        for note in verdict.alarms:
            self.alarms.raise_note(note)
        if verdict.setpoint is not None:
            self.supervisor.replace_setpoint(verdict.setpoint)
        if verdict.text is None or self.machine.state in _STOPPED:
            return
        self.supervisor.interrupt(verdict.text)
        self.master.quick_stop(hold=self.collision_desk.retracts(verdict))   # (held enabled for it)
        self.machine.go(State.FAULT, verdict.text)

    def poll_enabling(self, now: float) -> None:
        """The enabling switch's watchdog: released when the pendant stops refreshing it."""
        if self.enabling.poll(now):
            why = (f"enabling switch released by its watchdog (no refresh for {self.enabling.watchdog:g} s)")
            self.enabling_reason = "watchdog"
            self.log(why)                       # shown as what it is, whether or not anything moved
            self._enabling_dropped(why)

    def _enabling_dropped(self, why: str) -> None:
        if ModeRules.of(self.mode).needs_enabling:
            self.supervisor.stop_motion(why)

    def hold_while_brakes_open(self) -> None:
        """After enabling: hold, with the model's torque, for :attr:`brake_release_wait`."""
        if self.brake_release_wait <= 0:
            return
        q = self.master.feedback.position.copy()
        self.feedforward.reset(q)
        fb = self.master.feedback
        for _ in range(math.ceil(self.brake_release_wait / self.period - 1e-9)):
            self.model_torque = self.feedforward.torque(q)
            fb = self.master.cycle(q, self.feedforward.offset if self.send_feedforward else None)
        self._take_feedback(fb)

    def _take_feedback(self, fb) -> None:
        self.feedback = fb
        self.time = float(fb.time)

    # --- commands ---------------------------------------------------------------------------

    def handle(self, name: str, args: dict):
        """Run one kernel command (validated by the registry, or internal); returns its data."""
        handler = self._handlers.get(name)
        if handler is None:
            raise CommandError(f"the motion kernel has no command {name!r}")
        wall, cpu = _time.perf_counter(), _time.thread_time()
        try:
            return handler(**args)
        finally:
            self.observation.command_times.add(name, _time.perf_counter() - wall, _time.thread_time() - cpu)

    def servo_on(self) -> dict:
        state = self.machine.state
        if state in (State.IDLE, State.HELD, State.JOGGING, State.RUNNING):
            return {}   # already on
        self.machine.require(State.SERVO_OFF, action="servo_on")
        if self.estop_pressed:
            raise TransitionError("servo_on: the E-stop is pressed: release it and reset first")
        self._take_feedback(self.master.enable())
        self.hold_while_brakes_open()
        self.supervisor.hold_actual(self.master.feedback.position)
        self.machine.go(State.HELD if self.supervisor.run_active else State.IDLE, "servo on: drives enabled")
        return {}

    def servo_off(self) -> dict:
        if self.machine.state == State.SERVO_OFF:
            return {}
        self.machine.require(State.IDLE, State.HELD, action="servo_off")
        run = self.supervisor.run
        if run is not None and run.moving:
            raise TransitionError("servo_off: the robot is still stopping; wait until it stands")
        self.master.disable()
        self.machine.go(State.SERVO_OFF, "servo off: drives disabled")
        return {}

    def set_mode(self, mode: str) -> dict:
        new = Mode(mode)
        if new == self.mode:
            return {}
        self.supervisor.stop_motion(f"mode changed from {self.mode} to {new}")
        self.mode = new
        if self.supervisor.run is not None:
            self.supervisor.run.set_reduced(ModeRules.of(new).reduced_speed)
        self.log(f"mode {new}")
        return {}

    def set_enabling(self, state: str) -> dict:
        new = EnablingState(state)
        was = self.enabling.state
        self.enabling.set(new, self.time)
        self.enabling_reason = None if new == EnablingState.ENABLED else "operator"
        if new != EnablingState.ENABLED and was == EnablingState.ENABLED:
            self._enabling_dropped(f"enabling switch {new}")
        return {}

    def set_override(self, percent: float) -> dict:
        if not 1.0 <= percent <= 100.0:      # (the registry checked it; the motion guards itself too)
            raise CommandError(f"set_override: percent must be within 1..100, got {percent!r}")
        self.override = percent / 100.0
        return {}

    def teach_pose(self) -> dict:
        """The joints to store when teaching: the setpoint with servos on, else the actual position."""
        if self.machine.state in (State.RUNNING, State.JOGGING):
            raise TransitionError(f"teach: the robot is moving ({self.machine.state}); teach at rest")
        q = self.supervisor.q_cmd if self.feedback.enabled else np.asarray(self.feedback.position, dtype=float)
        return {"q": np.asarray(q, dtype=float).tolist()}

    def estop(self, pressed: bool) -> dict:
        """The E-stop button: pressed, a quick stop on every drive; released, reset clears it."""
        if not pressed:
            self.estop_pressed = False
            self.log("E-stop released: reset to clear it")
            return {}
        self.estop_pressed = True
        if self.machine.state == State.ESTOP:
            return {}
        self.supervisor.interrupt("E-stop pressed")
        self.alarms.raise_alarm(codes.ESTOP, "E-stop pressed: quick stop on every drive", self.time)
        self.machine.go(State.ESTOP, "E-stop pressed")     # from now on no setpoint moves
        self.master.quick_stop()
        return {}

    def reset(self) -> dict:
        state = self.machine.state
        if state == State.ESTOP and self.estop_pressed:
            raise TransitionError("reset: the E-stop is still pressed: release it first")
        if state in (State.FAULT, State.ESTOP):
            if self.cell.faults is not None:
                self.cell.faults.clear()
            self._take_feedback(self.master.fault_reset())
            self.master.disable()
            self.supervisor.hold_actual(self.master.feedback.position)
            verdict = self.safety.drain_master_alarms(stop=False)   # what the stop itself caused is part of this reset
            if verdict is not None:
                self.carry_out(verdict)
            self.alarms.reset(self.time)
            self.machine.go(State.SERVO_OFF, f"reset after {state}")
        else:
            self.alarms.reset(self.time)
        self.supervisor.clear_message()
        return {}

    def ack_alarm(self, id: int) -> dict:
        try:
            self.alarms.acknowledge(id, self.time)
        except KeyError:
            raise CommandError(f"ack_alarm: no alarm with id {id}") from None
        return {}

    def set_input(self, index: int, value: bool) -> dict:
        self.io.set_input(index, value)
        return {}

    def set_load(self, mass: float, cx: float = 0.0, cy: float = 0.0, cz: float = 0.0) -> dict:
        """The active load the dynamics assume (kg, mm in the flange frame) until a LOAD."""
        cog_mm = (cx, cy, cz)
        try:
            payload = Payload.of(mass, np.asarray(cog_mm, dtype=float) * 1e-3)
        except ValueError as exc:
            raise CommandError(f"set_load: {exc}") from None
        self.feedforward.set_payload(payload)
        self.log(f"load: {mass:g} kg at ({', '.join(f'{c:g}' for c in cog_mm)}) mm on the flange")
        return {}

    def inject_fault(self, axis: int, kind: str, force: float = 50.0, direction=None) -> dict:
        if self.cell.faults is None:
            raise CommandError("inject_fault: the drives on this bus are real, not simulated: nothing to inject")
        if kind == "collision":            # at the active tool's tip: where an obstacle meets it
            return self.collision_desk.inject_collision(force, direction)
        self.cell.faults.inject(axis, kind)
        self.log(f"fault injected: {kind} on axis {axis}")
        return {}

    def control_changed(self, control: int | None, lost: str | None) -> dict:
        """Who holds control now; ``lost``: why the controlling session lost it (motion stops)."""
        self.control_id = control
        if lost:
            self.enabling.release()
            self.enabling_reason = "control lost"
            self.alarms.raise_alarm(codes.CONTROL_LOST, f"{lost}: motion stopped", self.time, severity="warning")
            self.supervisor.stop_motion(lost)
        elif control is not None:
            self.log(f"session {control} has control")
        return {}

    def shutdown(self) -> None:
        """Close the alarm log (the cell, which owns the bus, is shut down by its owner)."""
        self.alarms.close()
