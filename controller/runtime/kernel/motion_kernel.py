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

Commands arrive between cycles (:meth:`handle`, see :mod:`controller.runtime.kernel.motion_commands`)
and events leave through ``sink(kind, data)``. The kernel never reads files, parses programs,
plans or talks to sockets: on the realtime clock it runs in a process of its own
(:mod:`controller.runtime.wire.kernel_port`), so no other work of the cabinet can delay a cycle; on the
lockstep clock the same code runs in the caller's process, deterministic.
"""

from __future__ import annotations

import math
import secrets
import time as _time
from collections import deque
from typing import Callable

import numpy as np

from controller.errors import CommandError
from controller.robot.dynamics import Payload
from controller.robot.feedforward import SetpointTorque
from controller.runtime.kernel.alarm_list import Alarm, AlarmList
from controller.runtime.kernel.collision import CollisionMonitor
from controller.runtime.kernel.digital_io import VirtualIO
from controller.runtime.kernel import program_commands as kernel_program_commands  # noqa: F401  (its handlers join HANDLERS)
from controller.runtime.kernel.motion_commands import HANDLERS
from controller.runtime.kernel.operating_modes import EnablingSwitch, Mode
from controller.runtime.kernel.recorder import Recorder
from controller.runtime.kernel.safety import SafetyMonitor
from controller.runtime.kernel.state_capture import capture_state
from controller.runtime.kernel.states import State, StateMachine, Transition
from controller.runtime.kernel.run_state import Segment
from controller.runtime.kernel.supervisor import MotionSupervisor
from controller.runtime.kernel.cycle_times import CycleTimer

#: Snapshot ("state" event) rate [Hz] in controller time.
STATE_RATE = 20.0
#: The rate while no session listens (the realtime port says so): the service side keeps a
#: recent state for the first session, every command's reply carries a fresh one anyway [Hz].
UNWATCHED_STATE_RATE = 1.0
#: [s] servo_on's wait for the holding brakes to open (assumed: the drives' 0.1 s release time
#: and a margin; a real cell would take its drives' brake parameters).
BRAKE_RELEASE_WAIT = 0.12


class CommandTimes:
    """Per kernel command: how often it ran, and its longest run [s] (wall, and CPU of the
    thread): a command runs between two cycles, so one that takes long delays the next one
    (servo_on and reset run bus cycles of their own, so their wall time is no delay)."""

    def __init__(self) -> None:
        self._times: dict[str, list] = {}

    def add(self, name: str, wall: float, cpu: float) -> None:
        entry = self._times.get(name)
        if entry is None:
            entry = self._times[name] = [0, 0.0, 0.0]
        entry[0] += 1
        if wall > entry[1]:
            entry[1], entry[2] = wall, cpu

    def slowest(self, count: int = 5) -> list[dict]:
        """The ``count`` commands of the longest single runs, longest first."""
        rows = sorted(self._times.items(), key=lambda kv: -kv[1][1])[:count]
        return [{"command": name, "runs": n, "longest_ms": [round(wall * 1e3, 3), round(cpu * 1e3, 3)]}
                for name, (n, wall, cpu) in rows]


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
        self.master = cell.master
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
        self.recorder = Recorder()
        self.cycles = CycleTimer()        # cycle times of the programs run (fed every period)
        self.program_name: str | None = None
        self.last_message: str | None = None
        self.hold_reason: str | None = None
        self.control_id: int | None = None
        #: Changes with every start of the kernel: a client sees a restart of the cabinet by it
        self.boot_id = secrets.token_hex(4)
        self.time = 0.0
        self.feedback = None
        self.frames: deque[dict] | None = None     # collected while a session monitors frames
        self._frame_tap = None
        self._next_snapshot = 0.0
        self.state_rate = STATE_RATE
        self._next_run_id = 1
        #: How long each kind of command held the kernel's thread (between two cycles)
        self.command_times = CommandTimes()
        fb = self.master.cycle(np.zeros(6))   # disabled axes hold their actual position
        self._take_feedback(fb)
        #: The model torque of each setpoint [N m at the joints], sent as torque feed-forward
        self.feedforward = SetpointTorque(robot, self.period)
        self.model_torque = np.zeros(6)
        #: Send the model torque to the drives (0x60B2); off, it is still computed and supervised
        self.send_feedforward = True
        #: The garbage collector's pauses in the kernel's own process (set there; None in-process)
        self.collector_pauses = None
        self.feedforward.reset(fb.position)
        #: Motion supervision (measured vs model torque); None where the drives' torque cannot
        #: mean anything: the inertia-only emulation has no gravity, friction or payload.
        plant = getattr(cell, "plant", None)
        physical = plant is None or getattr(plant, "plant", "inertia") != "inertia"
        self.collision = CollisionMonitor(robot) if physical else None
        self._section = None
        #: A jog's collision sensitivities (load identification), None: the cabinet's
        self.jog_section: tuple | None = None
        #: The flange2tcp (4, 4) the arm works with: the running program's TOOL (the last one
        #: after it), else the robot file's; where an injected obstacle meets the arm
        self.active_tool = np.array(robot.flange2tcp, dtype=float)
        #: Whether the model torque is worth its cost each cycle: drives that feel the arm use
        #: it (a real bus, the dynamics plant); the inertia-only emulation ignores 0x60B2.
        self.physical = physical
        #: After enabling, the drives hold while their holding brakes open: servo_on waits this
        #: long [s] before anything moves (the inertia-only emulation has no brakes)
        self.brake_release_wait = BRAKE_RELEASE_WAIT if physical else 0.0
        self._gear = np.array([j.gear_ratio for j in robot.joints])
        self.supervisor = MotionSupervisor(self, fb.position)
        self.safety = SafetyMonitor(self)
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

    # --- the cycle --------------------------------------------------------------------------

    def cycle(self) -> None:
        """One interpolation period (see the module docstring)."""
        now = self.time
        self.safety.poll_enabling(now)
        tick = getattr(self.io, "tick", None)
        if tick is not None:
            tick(now)
        q = self.supervisor.step(now, self.period)
        q_send = self.safety.check_setpoint(q)
        ff = self.feedforward
        run = self.supervisor.run
        segment = run.current if run is not None and isinstance(run.current, Segment) else None
        if segment is not None:
            if segment.payload is not None:
                ff.set_payload(segment.payload)         # a LOAD stays the active load after the run
            tool = segment.tool
            if tool is not None:
                self.active_tool = tool
            self._supervise_section(segment.supervision)
            self.jog_section = None
        elif self.jog_section is not None:              # load identification, until its fit
            self._supervise_section(self.jog_section)
        elif run is None or run.state.ended:
            self._supervise_section(None)               # the program's SUPERVISION ends with it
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
        self.safety.monitor(fb)
        self.recorder.record(self, fb)
        if self.time + 1e-9 >= self._next_snapshot:
            self._next_snapshot = self.time + 1.0 / self.state_rate
            if self.frames:
                batch = [self.frames.popleft() for _ in range(len(self.frames))]
                self.emit("frames", batch)
            self.emit("state", self.raw_state())

    def _supervise_section(self, percent) -> None:
        """A program section's collision sensitivities (None: the cabinet's), when they change."""
        if self.collision is not None and percent is not self._section:
            self._section = percent
            self.collision.set_section(percent)

    def set_watched(self, on: bool) -> None:
        """State events at :data:`STATE_RATE` while a session listens (the next cycle sends
        one), at :data:`UNWATCHED_STATE_RATE` while none does."""
        self.state_rate = STATE_RATE if on else UNWATCHED_STATE_RATE
        if on:
            self._next_snapshot = self.time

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

    def set_load(self, mass: float, cog_mm) -> None:
        """The active load the dynamics assume (kg, mm in the flange frame) until a LOAD."""
        try:
            payload = Payload.of(mass, np.asarray(cog_mm, dtype=float) * 1e-3)
        except ValueError as exc:
            raise CommandError(f"set_load: {exc}") from None
        self.feedforward.set_payload(payload)
        self.log(f"load: {mass:g} kg at ({', '.join(f'{c:g}' for c in cog_mm)}) mm on the flange")

    def _take_feedback(self, fb) -> None:
        self.feedback = fb
        self.time = float(fb.time)

    # --- commands ---------------------------------------------------------------------------

    def handle(self, name: str, args: dict):
        """Run one kernel command (validated by the registry, or internal); returns its data."""
        handler = HANDLERS.get(name)
        if handler is None:
            raise CommandError(f"the motion kernel has no command {name!r}")
        wall, cpu = _time.perf_counter(), _time.thread_time()
        try:
            return handler(self, **args)
        finally:
            self.command_times.add(name, _time.perf_counter() - wall, _time.thread_time() - cpu)

    def new_run_id(self) -> int:
        rid, self._next_run_id = self._next_run_id, self._next_run_id + 1
        return rid

    def request_steps(self, run_id: int, inputs: tuple, timed_out: bool) -> None:
        """The run's queue is empty: ask the service side for the next steps."""
        run = self.supervisor.run
        self.emit("need_steps", {"run": run_id, "inputs": list(inputs), "timed_out": timed_out,
                                 "reduced": bool(run.reduced) if run else False,
                                 "step_mode": bool(run.step_mode) if run else False})

    @property
    def run(self):
        """The program run (KernelRun) or None."""
        return self.supervisor.run

    @property
    def program_state(self) -> str:
        run = self.supervisor.run
        if run is not None:
            return run.state.value
        return "ready" if self.program_name else "none"

    # --- frames -----------------------------------------------------------------------------

    def monitor_frames(self, on: bool) -> None:
        if on and self._frame_tap is None:
            self.frames = deque(maxlen=5000)
            frames = self.frames

            def tap(msg) -> None:
                frames.append({"t": round(msg.timestamp, 6), "id": msg.arbitration_id,
                               "data": msg.data.hex(), "dir": "rx" if msg.is_rx else "tx"})

            self._frame_tap = tap
            self.master.add_listener(tap)
        elif not on and self._frame_tap is not None:
            self.master.remove_listener(self._frame_tap)
            self._frame_tap = None
            self.frames = None

    def shutdown(self) -> None:
        """Close the alarm log (the cell, which owns the bus, is shut down by its owner)."""
        self.alarms.close()

