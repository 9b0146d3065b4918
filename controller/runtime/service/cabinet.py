"""The virtual controller cabinet, service side: sessions, commands, files, interpreter, planner.

:class:`VirtualController` is what a pendant connects to (docs/api.md). It validates every
command against the registry (:mod:`controller.runtime.wire.registry`), checks control, and either
answers it here (:mod:`controller.runtime.service.cabinet_commands`) or hands it to the motion kernel
(:mod:`controller.runtime.kernel.motion_commands`) through a port (:mod:`controller.runtime.wire.kernel_port`):

- ``clock="realtime"``: the kernel runs in a process of its own, paced by the wall clock;
  nothing this side does (sockets, JSON, checking a large program, planning) can delay a cycle.
- ``clock="lockstep"``: the kernel runs here, and simulated time moves only through
  :meth:`advance` / :meth:`run_until`; runs are deterministic and faster than real time.

A program run is fed from here: the kernel asks for steps when its queue runs dry, and a
:class:`~controller.runtime.service.feeder.RunFeeder` (interpreter + planner) answers with planned
segments and I/O actions.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable

import numpy as np

from controller.cell import DEFAULT_PLANT, PLANTS
from controller.errors import ControllerError, PlanningError, ProgramError
from controller.language import Interpreter, ProgramLibrary
from controller.planner import Planner
from controller.robot import load_robot
from controller.robot.dynamics import Payload
from controller.runtime.service.feeder import RunFeeder
from controller.runtime.kernel.peripherals import load_cell_file
from controller.runtime.kernel.process import KernelConfig
from controller.runtime.service.planning import PlannerService
from controller.runtime.wire.kernel_port import KernelProcess, LocalKernel
from controller.runtime.wire.registry import CommandSpec
import controller.runtime.service.teach_commands  # noqa: F401  (its handlers join SERVICE_HANDLERS)
import controller.runtime.service.identify_commands  # noqa: F401  (its handlers join SERVICE_HANDLERS)
from controller.runtime.service.cabinet_commands import HANDLERS as SERVICE_HANDLERS
from controller.runtime.service.sessions import Session, SessionHub
from controller.runtime.wire.jsonrpc import Event


class VirtualController:
    """The cabinet. A context manager with an idempotent :meth:`shutdown`.

    Parameters
    ----------
    robot : robot name or file (``"sr4c"``), or a loaded RobotModel (lockstep only).
    programs_dir : the folder of ``*.prg`` programs.
    clock : ``"realtime"`` (the kernel in its own process) or ``"lockstep"`` (advanced by the caller).
    period : interpolation period [s], 0.001 to 0.016.
    interface, channel : the python-can bus of the cell; a channel of its own per controller
        (default: unique to this process and object).
    alarm_log : file to append alarms to (None: no file).
    bus_log : CAN log file (.asc, .log, .blf) of every frame, or None.
    cell_file : the cell's simulated peripherals (YAML), or None.
    plant : the emulated drives' plant, ``"dynamics"`` (the arm's weight, friction, brakes, hard
        stops: collision supervision on) or ``"inertia"`` (each axis a lone inertia); None: the
        cell file's ``plant:``, else ``drive_options["plant"]``, else
        :data:`~controller.cell.DEFAULT_PLANT` (dynamics).
    master_options, drive_options : extra keyword options for ``CanopenMaster`` / ``emulate_drives``.
    """

    def __init__(self, robot="sr4c", programs_dir: str | Path = "programs", clock: str = "realtime",
                 period: float = 0.004, interface: str = "virtual", channel: str | None = None,
                 alarm_log: str | Path | None = None, bus_log: str | Path | None = None,
                 cell_file: str | Path | None = None, plant: str | None = None,
                 master_options: dict | None = None, drive_options: dict | None = None):
        if clock not in ("realtime", "lockstep"):
            raise ValueError(f"clock must be 'realtime' or 'lockstep', got {clock!r}")
        if clock == "realtime" and not isinstance(robot, (str, Path)):
            raise ValueError("clock='realtime' runs the kernel in its own process: give the robot by "
                             "name or file (e.g. 'sr4c'), not as a loaded model")
        drive_options = dict(drive_options or {})
        if plant is None and cell_file:
            plant = load_cell_file(cell_file).plant
        if plant is not None:
            if plant not in PLANTS:
                raise ValueError(f"plant must be one of {', '.join(PLANTS)}, got {plant!r}")
            drive_options["plant"] = plant
        #: The emulated drives' plant (on a real bus: what the drives would be emulated with)
        self.plant = drive_options.setdefault("plant", DEFAULT_PLANT)
        self.robot = robot if hasattr(robot, "fk") else load_robot(robot)
        self.clock, self.period = clock, float(period)
        self.channel = channel or f"cabinet-{os.getpid()}-{id(self):x}"
        self.programs_dir = Path(programs_dir)
        self.library = ProgramLibrary(self.programs_dir, self.robot)
        self.planner = Planner(self.robot, period=self.period)
        source = robot if clock == "realtime" else None
        self.planning = PlannerService(self.planner, source, self.period)
        self.hub = SessionHub(self._control_lost, self._monitors_changed, self._watched_changed)
        self.program = None            # the loaded, checked program
        self.program_name: str | None = None
        self.feeder: RunFeeder | None = None
        self.last_error: str | None = None
        #: The load identification under way (``identify_load``), until ``load_identification``
        self.identification = None
        self._shutdown = False
        self._feed_worker = ThreadPoolExecutor(1, thread_name_prefix="run-feeder") if clock == "realtime" else None
        config = KernelConfig(robot=robot if clock == "realtime" else self.robot, clock=clock, period=self.period,
                              interface=interface, channel=self.channel,
                              alarm_log=str(alarm_log) if alarm_log else None,
                              bus_log=str(bus_log) if bus_log else None,
                              cell_file=str(cell_file) if cell_file else None,
                              master_options=dict(master_options or {}), drive_options=drive_options)
        try:
            self.port = (KernelProcess(config, self._on_kernel_event, self.robot) if clock == "realtime"
                         else LocalKernel(config, self._on_kernel_event))
        except BaseException:
            self.planning.shutdown()
            raise
        self.planning.wait_ready()
        self._watched_changed(False)     # no session yet: the kernel publishes slowly

    # --- sessions and commands ---------------------------------------------------------------

    def connect(self) -> Session:
        """A new client session (observer until it takes control)."""
        session = Session(self)
        if self.hub.add(session) and self.clock == "realtime":
            try:   # the reply brings the present state: the first snapshot is not a slow one's
                self.kernel_call("refresh_state")
            except ControllerError as exc:   # the kernel is gone: the session's commands say so
                self.last_error = str(exc)
        return session

    def execute(self, session: Session, spec: CommandSpec, args: dict) -> dict | None:
        """Run one validated command for ``session`` (called by Session.request)."""
        if self._shutdown:
            raise ControllerError("the controller is shut down")
        if spec.needs_control:
            self.hub.require_control(session, spec.name)
        if spec.name == "get_statistics" and self.hub.control is not session:
            return self.port.statistics()     # observers: the kernel's published copy, no cost to the cycle
        if spec.side == "kernel":
            return self.kernel_call(spec.name, args)
        return SERVICE_HANDLERS[spec.name](self, session, **args)

    def kernel_call(self, name: str, args: dict | None = None) -> Any:
        return self.port.call(name, args or {})

    def kernel_log(self, text: str) -> None:
        """A log line for every session, stamped by the kernel's clock."""
        self.hub.publish(Event("log", {"time": round(self.port.time, 4), "wall": time.time(), "text": text}))

    def kernel_state(self) -> str:
        return str(self.port.snapshot().get("state", "booting")) if self.clock == "realtime" \
            else self.port.kernel.machine.state.value

    def snapshot(self) -> dict:
        """The state snapshot: fresh in lockstep, the kernel's latest in realtime (at most
        1/20 s old, and never older than the last command's effect)."""
        return self.port.snapshot()

    def _control_lost(self, why: str) -> None:
        try:
            self.kernel_call("control_changed", {"control": None, "lost": why})
        except ControllerError as exc:
            self.last_error = str(exc)

    def _watched_changed(self, on: bool) -> None:
        # Said without waiting for the reply (the hub tells the changes in order, from whichever
        # thread closes a session); in lockstep every state is rendered for its caller anyway.
        if self.clock != "realtime":
            return
        try:
            self.port.send("watched", {"on": on})
        except ControllerError as exc:   # the kernel is gone: nothing to slow down
            self.last_error = str(exc)

    def _monitors_changed(self, on: bool) -> None:
        self.kernel_call("monitor_frames", {"on": on})

    def _on_kernel_event(self, kind: str, data: Any) -> None:
        if kind == "need_steps":
            if self._feed_worker is None:
                self._feed(data)
            else:
                self._feed_worker.submit(self._feed, data)
            return
        self.hub.publish(Event(kind, data))

    # --- program runs ---------------------------------------------------------------------------

    def _interpreter(self, from_line: int | None):
        if self.program is None:
            raise ControllerError("no program loaded: send load_program first")
        try:
            return Interpreter(self.program, self.robot, self.library, start_line=from_line)
        except ProgramError as exc:
            raise ControllerError(f"cannot start {self.program_name} at line {from_line}: {exc}") from None

    def start_run(self, step_mode: bool, from_line: int | None) -> dict:
        ready = self.kernel_call("run_prepare", {"fresh": True, "step_mode": step_mode})
        interp = self._interpreter(from_line)
        load = ready.get("load")
        feeder = RunFeeder(interp, self.planning, self.robot, np.asarray(ready["q"]), approach=from_line is not None,
                           active_load=Payload.of(load[0], np.asarray(load[1:])) if load else None)
        self.feeder = feeder
        self.kernel_call("run_start", {"program": self.program_name, "step_mode": step_mode, "from_line": from_line})
        return {}

    def resume_run(self, step_mode: bool) -> dict:
        ready = self.kernel_call("run_prepare", {"fresh": False, "step_mode": step_mode})
        approach = None
        if ready["interrupted"] and self.feeder is not None:
            approach = self.feeder.plan_approach(np.asarray(ready["q_now"]), np.asarray(ready["q_path"]),
                                                 ready["reduced"])
        self.kernel_call("run_resume", {"run": ready["run"], "approach": approach, "step_mode": step_mode})
        return {}

    def _feed(self, request: dict) -> None:
        """Answer the kernel's request for the next steps of run ``request['run']``."""
        feeder, rid = self.feeder, request["run"]
        try:
            if feeder is None:
                raise ControllerError("no program is being fed")
            steps, exhausted = feeder.prepare(request["inputs"], request["timed_out"], request["reduced"],
                                              request["step_mode"])
        except (ProgramError, PlanningError, ControllerError) as exc:
            text = exc.render() if hasattr(exc, "render") else str(exc)
            self._kernel_send("run_error", {"run": rid, "text": text})
            return
        except Exception as exc:   # noqa: BLE001 - the run ends with the reason, the cabinet stays up
            self._kernel_send("run_error", {"run": rid, "text": f"the planner failed: {exc!r}"})
            return
        try:
            self._kernel_send("run_steps", {"run": rid, "steps": steps, "exhausted": exhausted})
        except Exception as exc:   # noqa: BLE001 - e.g. a step that cannot travel: the run ends saying so
            self._kernel_send("run_error", {"run": rid, "text": f"the steps could not be handed to the motion "
                                                               f"kernel ({exc!r}); this is a bug"})

    def _kernel_send(self, name: str, args: dict) -> None:
        send = getattr(self.port, "send", None)
        if send is not None:
            send(name, args)
        else:
            self.port.call(name, args)

    @property
    def trajectories(self) -> list:
        """Every planned segment of the latest run, in order (for export)."""
        return self.feeder.trajectories if self.feeder is not None else []

    # --- time -----------------------------------------------------------------------------------

    @property
    def time(self) -> float:
        return self.port.time

    def advance(self, seconds: float) -> None:
        """Lockstep: run the cabinet for ``seconds`` of simulated time."""
        self._require_lockstep("advance")
        for _ in range(max(1, int(round(seconds / self.period)))):
            self.port.cycle()

    def run_until(self, predicate: Callable[[], bool], timeout: float) -> bool:
        """Run (lockstep) or wait (realtime) until ``predicate()`` holds, at most ``timeout``
        seconds of controller time (lockstep) or wall-clock time (realtime); True if it held."""
        if self.clock == "lockstep":
            end = self.time + timeout
            while self.time < end - 1e-12:
                if predicate():
                    return True
                self.port.cycle()
            return bool(predicate())
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            if self.port.loop_error is not None:
                raise ControllerError(str(self.port.loop_error))
            time.sleep(0.002)
        return bool(predicate())

    @property
    def loop_error(self) -> BaseException | None:
        """Why the kernel stopped, if it did (None while it runs)."""
        return self.port.loop_error

    def _require_lockstep(self, what: str) -> None:
        if self.clock != "lockstep":
            raise ControllerError(f"{what} needs clock='lockstep' (this controller runs in realtime)")

    # --- the in-process kernel (lockstep): for tests, `controller run` and benchmarks -----------

    @property
    def kernel(self):
        """The MotionKernel itself (lockstep only: in realtime it lives in another process)."""
        self._require_lockstep("the kernel object")
        return self.port.kernel

    machine = property(lambda self: self.kernel.machine)
    io = property(lambda self: self.kernel.io)
    alarms = property(lambda self: self.kernel.alarms)
    recorder = property(lambda self: self.kernel.recorder)
    enabling = property(lambda self: self.kernel.enabling)
    master = property(lambda self: self.kernel.master)
    feedback = property(lambda self: self.kernel.feedback)
    q_cmd = property(lambda self: self.kernel.supervisor.q_cmd)
    mode = property(lambda self: self.kernel.mode)
    override = property(lambda self: self.kernel.override)
    program_state = property(lambda self: self.kernel.program_state)
    last_message = property(lambda self: self.kernel.last_message)
    run = property(lambda self: self.kernel.run)

    def wait_ready(self) -> None:
        """Compatibility: the cabinet is ready when the constructor returns."""

    # --- lifecycle ------------------------------------------------------------------------------

    def shutdown(self) -> None:
        """Stop the kernel (drives disabled, bus closed), the planner and the sessions (idempotent)."""
        if self._shutdown:
            return
        self._shutdown = True
        self.hub.close_all()
        if self._feed_worker is not None:
            self._feed_worker.shutdown(wait=False, cancel_futures=True)
        self.planning.shutdown()
        self.port.shutdown()

    def __enter__(self) -> "VirtualController":
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()

