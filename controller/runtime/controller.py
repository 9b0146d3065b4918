"""The virtual controller cabinet: six emulated drives, the CANopen master and the cyclic loop.

:class:`VirtualController` owns the bus (``controller.bus``), the state machine, the mode, the
enabling switch, I/O and alarms, the jog and the program run, and serves its API to sessions
(``connect()``). One cycle, every interpolation period:

1. apply the enabling-switch watchdog; compute the next setpoint (jog, program, or stand still);
2. ``master.cycle(setpoint)``: one SYNC, the drives' feedback;
3. monitor: drive faults and EMCY alarms, late cycles, T1 speed; publish a state snapshot every
   1/20 s of controller time.

Nothing slow happens in the loop: planning runs in a worker thread (realtime) or between cycles
(lockstep), and commands only set intents under the lock.

Clocks: ``"realtime"`` runs the loop in a thread paced by the master at the period (what the
pendant uses). ``"lockstep"`` has no thread: simulated time advances only through
:meth:`advance` and :meth:`run_until`, so tests and ``controller run`` are deterministic and
faster than real time.
"""

from __future__ import annotations

import os
import queue
import sys
from collections import deque
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Callable

import numpy as np

from controller.bus import CanopenMaster, emulate_drives
from controller.bus.clock import realtime_priority
from controller.errors import CommandError, ControllerError
from controller.language import ProgramLibrary
from controller.planner import Planner
from controller.robot import load_robot
from controller.runtime import alarms as codes
from controller.runtime.alarms import Alarm, AlarmList
from controller.runtime.api import Event, Session
from controller.runtime.handlers import CommandHandlers
from controller.runtime.io import VirtualIO
from controller.runtime.peripherals import load_cell_file
from controller.runtime.planning import PlannerService
from controller.runtime.modes import T1_TCP_SPEED, EnablingSwitch, Mode, ModeRules
from controller.runtime.recorder import Recorder
from controller.runtime.snapshot import build_snapshot
from controller.runtime.states import State, StateMachine, Transition

#: Snapshot ("state" event) rate [Hz] in controller time.
STATE_RATE = 20.0
#: Realtime only: the emulated drives share the CPU with everything else on this machine (a
#: desktop, not a realtime kernel), so they tolerate 100 ms without SYNC (25 periods of 4 ms)
#: before they fault, instead of 3 periods; a stall shorter than that shows as late cycles.
REALTIME_MASTER_OPTIONS = {"sync_timeout_periods": 25}
#: Realtime: a get_state within this many wall seconds of the last snapshot gets that one.
SNAPSHOT_REUSE = 0.010
#: The T1 monitor trips above this commanded TCP speed [m/s] (cap plus sampling noise).
T1_MONITOR = T1_TCP_SPEED * 1.03 + 1e-3


class VirtualController(CommandHandlers):
    """The cabinet. A context manager with an idempotent :meth:`shutdown`.

    Parameters
    ----------
    robot : robot name or file (``"sr4c"``), or a loaded RobotModel.
    programs_dir : the folder of ``*.prg`` programs.
    clock : ``"realtime"`` (a loop thread) or ``"lockstep"`` (advanced by the caller).
    period : interpolation period [s], 0.001 to 0.016.
    interface, channel : the python-can bus of the cell; a channel of its own per controller
        (default: unique to this process and object).
    alarm_log : file to append alarms to (None: no file).
    bus_log : CAN log file (.asc, .log, .blf) of every frame, or None.
    master_options, drive_options : extra keyword options for ``CanopenMaster`` / ``emulate_drives``.
    cell_file : a cell file (simulated peripherals, ``controller.runtime.peripherals``) or None.
    """

    def __init__(self, robot="sr4c", programs_dir: str | Path = "programs", clock: str = "realtime",
                 period: float = 0.004, interface: str = "virtual", channel: str | None = None,
                 alarm_log: str | Path | None = None, bus_log: str | Path | None = None,
                 master_options: dict | None = None, drive_options: dict | None = None,
                 cell_file: str | Path | None = None):
        if clock not in ("realtime", "lockstep"):
            raise ValueError(f"clock must be 'realtime' or 'lockstep', got {clock!r}")
        self.robot = robot if hasattr(robot, "fk") else load_robot(robot)
        self.clock, self.period = clock, float(period)
        self.channel = channel or f"cabinet-{os.getpid()}-{id(self):x}"
        self.programs_dir = Path(programs_dir)
        self.library = ProgramLibrary(self.programs_dir, self.robot)
        self.planner = Planner(self.robot, period=self.period)
        # realtime: plan in a process of its own (a robot given by name or file can be loaded there)
        source = robot if clock == "realtime" and isinstance(robot, (str, Path)) else None
        self.planning = PlannerService(self.planner, source, self.period)
        self._lock = threading.RLock()
        self._events: list[Event] = []
        self.io = VirtualIO()
        if cell_file is not None:
            self.io.attach(load_cell_file(cell_file))
        self.alarms = AlarmList(alarm_log, on_alarm=self._on_alarm)
        self.machine = StateMachine(lambda: self.time, self._on_transition)
        self.mode = Mode.T1
        self.override = 1.0
        self.enabling = EnablingSwitch()
        self.estop_pressed = False
        self.sessions: list[Session] = []
        self.control: Session | None = None
        self.recorder = Recorder()
        self.jog = None            # ContinuousJog or TrajectoryExecutor (incremental)
        self.program = None        # the loaded program (controller.language Program)
        self.program_name: str | None = None
        self.run = None            # ProgramRun
        self.program_state = "none"
        self.last_error: str | None = None
        self.last_message: str | None = None
        self._jog_halting = False
        self._next_snapshot = 0.0
        self._snapshot: dict | None = None
        self._snapshot_at = float("-inf")
        self._frames: deque[dict] = deque(maxlen=5000)   # filled by the bus threads
        self._frame_listener = None
        self._shutdown = False
        self._bus_requests: queue.Queue = queue.Queue()
        self._worker = ThreadPoolExecutor(1, thread_name_prefix="planner") if clock == "realtime" else None
        self._loop_thread: threading.Thread | None = None
        self._loop_error: BaseException | None = None
        self.time = 0.0
        self.feedback = None
        self._drives = emulate_drives(self.robot, interface=interface, channel=self.channel,
                                      **(drive_options or {}))
        self._drives.__enter__()
        try:
            options = dict(REALTIME_MASTER_OPTIONS if clock == "realtime" else {})
            options.update(master_options or {})
            self.master = CanopenMaster(self.robot, interface=interface, channel=self.channel,
                                        clock=clock, period=self.period, log=str(bus_log) if bus_log else None,
                                        **options)
            self.master.boot()
            self.master.configure()
            fb = self.master.cycle(np.zeros(6))   # disabled axes hold their actual position
            self._take_feedback(fb)
            self.q_cmd = fb.position.copy()
            self.q_prev = self.q_cmd.copy()
        except BaseException:
            self._drives.__exit__(None, None, None)
            self.planning.shutdown()
            raise
        self.machine.go(State.SERVO_OFF, f"booted: {len(fb.state)} drives configured (CSP, {self.period * 1e3:g} ms)")
        self._flush_events()
        if clock == "realtime":
            # the loop must get the interpreter back within a fraction of a period when a command
            # or the planner thread runs Python code (the default switch interval is 5 ms)
            sys.setswitchinterval(min(sys.getswitchinterval(), 0.0005))
            self._loop_thread = threading.Thread(target=self._loop, name="cabinet-loop", daemon=True)
            self._loop_thread.start()
        self.planning.wait_ready()   # (the loop already cycles, so the drives see their SYNCs)

    # --- sessions -------------------------------------------------------------------------

    def connect(self) -> Session:
        """A new client session (observer until it takes control)."""
        session = Session(self)
        with self._lock:
            self.sessions.append(session)
        return session

    def _execute(self, session: Session, name: str, spec, args: dict) -> dict | None:
        """Run one validated command for ``session`` (called by Session.request)."""
        if self._shutdown:
            raise ControllerError("the controller is shut down")
        try:
            with self._lock:
                if spec.needs_control and self.control is not session:
                    holder = f"session {self.control.id} holds it" if self.control else "nobody holds it"
                    raise CommandError(f"{name} needs control ({holder}): send take_control first")
                handler = getattr(self, "cmd_" + name)
                if not getattr(handler, "unlocked", False):
                    return handler(session, **args)
            return handler(session, **args)
        finally:
            if name != "get_state":
                self._snapshot_at = float("-inf")   # a command's effect shows in the next get_state
            self._flush_events()

    def _session_closed(self, session: Session) -> None:
        with self._lock:
            if session in self.sessions:
                self.sessions.remove(session)
            if session.monitor_frames:
                session.monitor_frames = False
                self._update_frame_listener()
            if self.control is session:
                self.control = None
                self._control_lost(f"the controlling session {session.id} disconnected")
        self._flush_events()

    # --- events ---------------------------------------------------------------------------

    def _emit(self, kind: str, data) -> None:
        with self._lock:
            self._events.append(Event(kind, data))

    def _flush_events(self) -> None:
        with self._lock:
            events, self._events = self._events, []
            sessions = list(self.sessions)
        for event in events:
            for s in sessions:
                try:
                    s.deliver(event)
                except Exception as exc:   # a broken subscriber must not stop the cabinet
                    self.last_error = f"event subscriber of session {s.id} failed: {exc!r}"

    def _on_transition(self, tr: Transition) -> None:
        self._snapshot_at = float("-inf")
        self._emit("log", {"time": round(tr.time, 4), "text": tr.text()})

    def _on_alarm(self, alarm: Alarm) -> None:
        self._emit("alarm", alarm.as_dict())
        self._emit("log", {"time": round(alarm.time, 4),
                           "text": f"alarm {alarm.as_dict()['code']}" + (f" axis {alarm.axis}" if alarm.axis else "")
                           + f": {alarm.text}"})

    def log(self, text: str) -> None:
        """A line for every session's log (not a state change)."""
        self._emit("log", {"time": round(self.time, 4), "text": text})

    def snapshot(self) -> dict:
        """The state snapshot now. On the realtime clock one built less than 10 ms ago is reused,
        so clients polling ``get_state`` cannot load the loop's process with snapshots."""
        with self._lock:
            now = time.monotonic()
            if self._loop_thread is not None and self._snapshot is not None \
                    and now - self._snapshot_at < SNAPSHOT_REUSE:
                return self._snapshot
            self._snapshot, self._snapshot_at = build_snapshot(self), now
            return self._snapshot

    # --- the cyclic loop --------------------------------------------------------------------

    def _loop(self) -> None:
        try:
            with realtime_priority() as granted:
                self.log("cyclic task: realtime priority (SCHED_FIFO)" if granted
                         else "cyclic task: normal priority (the OS refused SCHED_FIFO: expect more late cycles)")
                while not self._shutdown:
                    self._tick()
        except BaseException as exc:   # keep the reason: shutdown() and get_state report it
            self._loop_error = exc
            self.last_error = f"the cyclic loop stopped: {exc!r}"

    def _bus_call(self, fn: Callable[[], object], timeout: float = 5.0):
        """Run a master call that runs cycles itself (enable, disable, fault reset) in the loop's
        thread, so that only one thread ever talks to the bus; returns its result."""
        if self._loop_thread is None or threading.current_thread() is self._loop_thread:
            return fn()
        future: Future = Future()
        self._bus_requests.put((fn, future))
        self._lock.release()    # let the loop run while we wait (commands hold the lock)
        try:
            return future.result(timeout=timeout)
        finally:
            self._lock.acquire()

    def _run_bus_requests(self) -> None:
        while True:
            try:
                fn, future = self._bus_requests.get_nowait()
            except queue.Empty:
                return
            try:
                with self._lock:
                    future.set_result(fn())
            except BaseException as exc:
                future.set_exception(exc)

    def _submit(self, fn: Callable) -> Future:
        """Planning work: a worker thread in realtime, at once in lockstep."""
        if self._worker is not None:
            return self._worker.submit(fn)
        future: Future = Future()
        try:
            future.set_result(fn())
        except BaseException as exc:
            future.set_exception(exc)
        return future

    def _tick(self) -> None:
        if self._loop_thread is None:
            with self._lock:   # lockstep: a cycle and a command (which may run cycles) take turns
                self._cycle()
        else:
            self._run_bus_requests()
            self._cycle()

    def _cycle(self) -> None:
        with self._lock:
            now = self.time
            self.io.tick(now)
            if self.enabling.poll(now):
                self._enabling_dropped("enabling switch released by its watchdog (no refresh for "
                                       f"{self.enabling.watchdog:g} s)")
            q = self._motion_step(now, self.period)
            self.q_prev, self.q_cmd = self.q_cmd, q
            self._check_setpoint(q)
            q_send = self.q_cmd
        fb = self.master.cycle(q_send)
        with self._lock:
            self._take_feedback(fb)
            self._monitor(fb)
            if self.time + 1e-9 >= self._next_snapshot:
                self._next_snapshot = self.time + 1.0 / STATE_RATE
                if self.sessions:
                    if self._frames:
                        batch = [self._frames.popleft() for _ in range(len(self._frames))]
                        self._emit("frames", batch)
                    self._snapshot, self._snapshot_at = build_snapshot(self), time.monotonic()
                    self._emit("state", self._snapshot)
        self._flush_events()

    def _take_feedback(self, fb) -> None:
        self.feedback = fb
        self.time = float(fb.time)

    def advance(self, seconds: float) -> None:
        """Lockstep: run the cabinet for ``seconds`` of simulated time."""
        self._require_lockstep("advance")
        for _ in range(max(1, int(round(seconds / self.period)))):
            self._tick()

    def run_until(self, predicate: Callable[[], bool], timeout: float) -> bool:
        """Run (lockstep) or wait (realtime) until ``predicate()`` holds, at most ``timeout``
        seconds of controller time (lockstep) or wall-clock time (realtime); True if it held."""
        if self.clock == "lockstep":
            end = self.time + timeout
            while self.time < end - 1e-12:
                if predicate():
                    return True
                self._tick()
            return bool(predicate())
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            if self._loop_error is not None:
                raise ControllerError(self.last_error or "the cyclic loop stopped")
            time.sleep(0.002)
        return bool(predicate())

    @property
    def loop_error(self) -> BaseException | None:
        """Why the realtime loop stopped, if it did (None while it runs)."""
        return self._loop_error

    def _require_lockstep(self, what: str) -> None:
        if self.clock != "lockstep":
            raise ControllerError(f"{what} needs clock='lockstep' (this controller runs in realtime)")

    # --- motion ---------------------------------------------------------------------------

    def _motion_step(self, now: float, dt: float) -> np.ndarray:
        state = self.machine.state
        if state == State.JOGGING and self.jog is not None:
            return self._jog_step(now, dt)
        if state in (State.RUNNING, State.HELD) and self.run is not None:
            if self.run.interrupted:
                return self.q_cmd      # stopped off the path: continue first plans the way back
            q = self.run.tick(dt, self.override)
            self._after_run_tick()
            return self.q_cmd if q is None else q
        return self.q_cmd

    def _check_setpoint(self, q: np.ndarray) -> None:
        lim = self.robot.limits
        if not lim.within(q, tol=1e-6):
            bad = int(np.argmax((q < lim.lower - 1e-6) | (q > lim.upper + 1e-6)))
            self.q_cmd = np.clip(q, lim.lower, lim.upper)
            self.fault(codes.JOINT_LIMIT, f"setpoint beyond the limit of {self.robot.joint_names[bad]}: "
                       "motion stopped", axis=bad + 1)
            return
        if ModeRules.of(self.mode).reduced_speed and self.machine.state in (State.RUNNING, State.HELD, State.JOGGING):
            p = self.robot.fk(np.stack([self.q_prev, q]))[:, :3, 3]
            v = float(np.linalg.norm(p[1] - p[0])) / self.period
            if v > T1_MONITOR:
                self.fault(codes.T1_SPEED, f"T1 speed monitor: TCP at {v * 1e3:.0f} mm/s, above "
                           f"{T1_TCP_SPEED * 1e3:.0f} mm/s")

    # --- monitoring -----------------------------------------------------------------------

    def _monitor(self, fb) -> None:
        while True:
            try:
                a = self.master.alarms.get_nowait()
            except queue.Empty:
                break
            if a.code == 0x0000:
                continue
            self.alarms.raise_alarm(a.code, f"{a.meaning} ({a.source})", a.time, axis=a.axis)
            if self.machine.state not in (State.FAULT, State.ESTOP, State.BOOTING):
                self.fault(None, f"axis {a.axis}: 0x{a.code:04X} {a.meaning}")
        faulted = fb.faulted_axes
        if faulted and self.machine.state not in (State.FAULT, State.ESTOP):
            self.fault(codes.DRIVE_FAULT, f"drive fault on axis {', '.join(map(str, faulted))}",
                       axis=faulted[0])
        if getattr(fb, "late", False):
            self.alarms.raise_alarm(codes.LATE_CYCLE, "late cycle: the loop missed its deadline "
                                    "(the machine is busy)", self.time, severity="warning")
        if self.machine.state in (State.SERVO_OFF, State.FAULT, State.ESTOP, State.BOOTING):
            self.q_cmd = np.array(fb.position, dtype=float)   # no jump when the drives come back
            self.q_prev = self.q_cmd.copy()
        self.recorder.record(self, fb)

    def fault(self, code: int | None, text: str, axis: int | None = None) -> None:
        """Enter FAULT: alarm, safe stop (quick stop on every drive), program interrupted."""
        if code is not None:
            self.alarms.raise_alarm(code, text, self.time, axis=axis)
        if self.machine.state in (State.FAULT, State.ESTOP, State.BOOTING):
            return
        self._interrupt_motion()
        self.master.quick_stop()
        self.machine.go(State.FAULT, text)

    def _interrupt_motion(self) -> None:
        """The robot is stopped by the drives, not along the path: remember where to resume."""
        self.jog = None
        if self.run is not None and not self.run.finished:
            if self.run.current is not None and hasattr(self.run.current, "executor"):
                self.run.current.executor.ramp.reset(0.0)
            self.run.held = True
            self.run.interrupted = True
            self.program_state = "interrupted"

    def _control_lost(self, why: str) -> None:
        self.enabling.release()
        self.alarms.raise_alarm(codes.CONTROL_LOST, f"{why}: motion stopped", self.time, severity="warning")
        self._stop_motion(why)

    def _enabling_dropped(self, why: str) -> None:
        if ModeRules.of(self.mode).needs_enabling:
            self._stop_motion(why)

    def _stop_motion(self, why: str) -> None:
        """A controlled stop on the path: a program holds, a jog stops."""
        state = self.machine.state
        if state == State.RUNNING and self.run is not None:
            self.run.held = True
            self.program_state = "held"
            self.machine.go(State.HELD, why)
        elif state == State.JOGGING and self.jog is not None:
            self._jog_stop(why)

    def shutdown(self) -> None:
        """Stop the loop, disable the drives, close the bus and files (idempotent)."""
        if self._shutdown:
            return
        self._shutdown = True
        if self._loop_thread is not None:
            self._loop_thread.join(timeout=5.0)
        if self._worker is not None:
            self._worker.shutdown(wait=False, cancel_futures=True)
        self.planning.shutdown()
        with self._lock:
            sessions = list(self.sessions)
        for s in sessions:
            s.closed = True
        try:
            self.master.shutdown()
        finally:
            self._drives.__exit__(None, None, None)
            self.alarms.close()

    def __enter__(self) -> "VirtualController":
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()
