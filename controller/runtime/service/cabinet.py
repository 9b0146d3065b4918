"""The virtual controller cabinet, service side: sessions, commands, files, interpreter, planner.

:class:`VirtualController` is what a pendant connects to (docs/api.md). It validates every
command against the command table (:mod:`controller.runtime.wire.registry`), checks control,
and either answers it on this side (a method of its owner: this cabinet for control and
state, :class:`~controller.runtime.service.program_desk.ProgramDesk` for files,
:class:`~controller.runtime.service.teach_desk.TeachDesk` for teaching and jogging,
:class:`~controller.runtime.service.run_control.RunControl` for runs) or hands it to the motion
kernel through a port (:mod:`controller.runtime.service.kernel_port`):

- ``clock="realtime"``: the kernel runs in a process of its own, paced by the wall clock;
  nothing this side does (sockets, JSON, checking a large program, planning) can delay a cycle.
- ``clock="lockstep"``: the kernel runs here, and simulated time moves only through
  :meth:`advance` / :meth:`run_until`; runs are deterministic and faster than real time.

A program run is fed from here: the kernel asks for steps when its queue runs dry, and a
:class:`~controller.runtime.service.feeder.RunFeeder` (interpreter + planner) answers with planned
segments and I/O actions.
"""

from __future__ import annotations

import logging
import math
import os
import threading
import time
from pathlib import Path
from typing import Any, Callable

from controller.cell import DEFAULT_PLANT, PLANTS
from controller.errors import ControllerError
from controller.motion.rotations import matrix_to_pose
from controller.planner import Planner
from controller.robot import RobotModel, load_robot
from controller.runtime.kernel.jog import ANGULAR_SPEED, JOINT_FRACTION, LINEAR_SPEED
from controller.runtime.kernel.peripherals import load_cell_file
from controller.runtime.kernel.process import KernelConfig
from controller.drives.drive_set import DEFAULT_NODE_IDS
from controller.runtime.kernel.alarm_list import STORED_PARAMETERS
from controller.runtime.service.kernel_port import KernelProcess, LocalKernel
from controller.runtime.service.stored_parameters import drives_folder, stored_findings
from controller.runtime.service.planning import PlannerService
from controller.runtime.service.program_desk import ProgramDesk
from controller.runtime.service.run_control import RunControl
from controller.runtime.service.load_desk import LoadDesk
from controller.runtime.service.sessions import Session, SessionHub
from controller.runtime.service.teach_desk import TeachDesk
from controller.runtime.wire.jsonrpc import Event
from controller.runtime.wire.registry import CommandSpec, handlers

logger = logging.getLogger(__name__)

#: Seconds after the kernel is ready at which the planner's process starts when no session has
#: taken control before (a session taking control starts it at once).
PLANNER_START_DELAY = 1.0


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
        began = time.monotonic()
        drive_options = dict(drive_options or {})
        if plant is None and cell_file:
            plant = load_cell_file(cell_file).plant
        if plant is not None:
            if plant not in PLANTS:
                raise ValueError(f"plant must be one of {', '.join(PLANTS)}, got {plant!r}")
            drive_options["plant"] = plant
        #: The emulated drives' plant (on a real bus: what the drives would be emulated with)
        self.plant = drive_options.setdefault("plant", DEFAULT_PLANT)
        self.robot = robot if isinstance(robot, RobotModel) else load_robot(robot)
        self.clock, self.period = clock, float(period)
        self.channel = channel or f"cabinet-{os.getpid()}-{id(self):x}"
        self.planner = Planner(self.robot, period=self.period)
        source = robot if clock == "realtime" else None
        # its process starts once the kernel's is ready (below)
        self.planning = PlannerService(self.planner, source, self.period, start=clock != "realtime")
        self.hub = SessionHub(self._control_lost, self._monitors_changed, self._watched_changed)
        self.programs = ProgramDesk(self, Path(programs_dir))
        self.teach = TeachDesk(self, self.programs)
        self.runs = RunControl(self, self.programs, threaded=clock == "realtime")
        self.loads = LoadDesk(self)
        self._handlers = handlers("service", {"cabinet": self, "programs": self.programs, "teach": self.teach,
                                              "runs": self.runs, "loads": self.loads})
        self.last_error: str | None = None
        self._shutdown = False
        config = KernelConfig(robot=robot if clock == "realtime" else self.robot, clock=clock, period=self.period,
                              interface=interface, channel=self.channel,
                              alarm_log=str(alarm_log) if alarm_log else None,
                              bus_log=str(bus_log) if bus_log else None,
                              cell_file=str(cell_file) if cell_file else None,
                              master_options=dict(master_options or {}), drive_options=drive_options)
        # what the drives stored goes at their boot: looked at first (stored_parameters)
        folder = drives_folder(interface, config.master_options, drive_options)
        findings = stored_findings(self.robot, folder, config.master_options.get("node_ids", DEFAULT_NODE_IDS)) \
            if folder is not None else []
        try:
            self.port = (KernelProcess(config, self._on_kernel_event, self.robot) if clock == "realtime"
                         else LocalKernel(config, self._on_kernel_event))
        except BaseException:
            self.planning.shutdown()
            self.runs.shutdown()
            raise
        # On a busy machine two processes loading their modules at once each take about as long as
        # both one after the other: the kernel's start (the drives' boot) then waited for the
        # planner's imports. The planner's process starts once a session has taken control (the
        # pendant reconnecting after a restart needs none of it), or PLANNER_START_DELAY after
        # now; control, jogging and the state need no planner, and a first plan waits for it.
        self._planner_timer = threading.Timer(PLANNER_START_DELAY, self.planning.start)
        self._planner_timer.daemon = True
        self._planner_timer.start()
        self._built = time.monotonic()
        #: How long this cabinet took to start [s], by phase (the planner's: :meth:`wait_ready`)
        self.boot_seconds = {**self.port.boot_seconds, "cabinet": self._built - began}
        for axis, text in findings:
            logger.warning("%s", text)
            self.kernel_call("service_warning", {"code": STORED_PARAMETERS, "text": text, "axis": axis})
        self._watched_changed(False)     # no session yet: the kernel publishes slowly

    def wait_ready(self, timeout: float = 60.0) -> None:
        """Wait until the planner's process has loaded the robot (realtime). The cabinet takes
        sessions before: control, jogging and the state need no planner, and a run's or a
        move's first plan waits for it; this only says when it is there (or why it is not)."""
        self.planning.start()
        try:
            self.planning.wait_ready(timeout)
        except Exception as exc:   # noqa: BLE001 - a pool that broke or timed out, said as it is
            raise ControllerError(f"the planner's process did not start: {exc!r}") from None
        if self.planning.boot_seconds and "planner ready after the cabinet" not in self.boot_seconds:
            self.boot_seconds.update({**self.planning.boot_seconds,
                                      "planner ready after the cabinet": max(0.0, time.monotonic() - self._built)})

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
        return self._handlers[spec.name](session, **args)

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
        self.kernel_call("frame_tap", {"on": on})

    def _on_kernel_event(self, kind: str, data: Any) -> None:
        if kind == "need_steps":
            self.runs.need_steps(data)
            return
        self.hub.publish(Event(kind, data))

    # --- commands: control and observation ------------------------------------------------------

    def take_control(self, session: Session, force: bool) -> dict:
        self.hub.take(session, force)
        self.kernel_call("control_changed", {"control": session.id, "lost": None})
        if not self.planning.started:  # (see __init__) beside the reply, not before it: a spawn takes a while
            threading.Thread(target=self.planning.start, name="planner-start", daemon=True).start()
        return {"session": session.id}

    def release_control(self, session: Session, force: bool) -> dict:
        self.hub.release(session)
        return {}

    def get_state(self, session: Session) -> dict:
        return self.snapshot()

    def monitor_frames(self, session: Session, on: bool, filter: str, rows: int) -> dict:
        self.hub.set_monitor(session, on, filter, rows)
        return {}

    def get_robot(self, session: Session) -> dict:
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
                    "d": round(float(d) * 1e3, 6), "offset": round(float(off) * deg, 6)} for a, al, d, off in r.dh],
            "base": pose(r.world2base), "tool": pose(r.flange2tcp),
            "home": [round(float(v) * deg, 6) for v in r.home],
            "period": self.period,
            # what a jog at 100 % jog speed does (kernel/jog.py): each joint alone, the TCP
            "jog": {"joint_deg_s": [round(float(v) * JOINT_FRACTION * deg, 6) for v in r.limits.velocity],
                    "linear_mm_s": round(LINEAR_SPEED * 1e3, 6), "angular_deg_s": round(ANGULAR_SPEED * deg, 6)},
        }

    @property
    def programs_dir(self) -> Path:
        """The folder of the cabinet's programs (and of tools.yaml, cell.yaml beside them)."""
        return self.programs.programs_dir

    @property
    def trajectories(self) -> list:
        """Every planned segment of the latest run, in order (for export)."""
        return self.runs.trajectories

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

    # --- lifecycle ------------------------------------------------------------------------------

    def shutdown(self) -> None:
        """Stop the kernel (drives disabled, bus closed), the planner and the sessions (idempotent)."""
        if self._shutdown:
            return
        self._shutdown = True
        self.hub.close_all()
        self.runs.shutdown()
        self._planner_timer.cancel()
        self.planning.shutdown()
        self.port.shutdown()

    def __enter__(self) -> "VirtualController":
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()

