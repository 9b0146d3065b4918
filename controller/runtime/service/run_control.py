"""The service side of a program run: its start, step and continue, and feeding it.

:class:`RunControl` owns the run's :class:`~controller.runtime.service.feeder.RunFeeder`
(interpreter and planner); its methods ``run``, ``step`` and ``continue_run`` are the commands of
the command table. It asks the kernel whether a run may start (``run_prepare``), builds the
interpreter at the line asked for, and starts the kernel's run (``run_start``); when the
kernel's queue of steps runs dry it answers ``need_steps`` (in a worker thread of its own on
the realtime clock, so a slow plan never holds the thread that reads the kernel's events).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from controller.errors import ControllerError, PlanningError, ProgramError
from controller.language import Interpreter
from controller.robot.dynamics import Payload
from controller.runtime.service.feeder import RunFeeder
from controller.runtime.service.program_desk import render


class RunControl:
    """Program runs, as the service side sees them (see the module docstring).

    Parameters
    ----------
    cabinet : the VirtualController (robot, planner service, kernel port).
    programs : the ProgramDesk whose loaded program runs.
    threaded : answer the kernel's requests for steps in a worker thread (realtime).
    """

    def __init__(self, cabinet, programs, threaded: bool):
        self.cabinet = cabinet
        self.programs = programs
        self.feeder: RunFeeder | None = None
        self._worker = ThreadPoolExecutor(1, thread_name_prefix="run-feeder") if threaded else None

    # --- commands ---------------------------------------------------------------------------

    def run(self, session, from_line: int | None) -> dict:
        return self._start(step_mode=False, from_line=from_line)

    def step(self, session) -> dict:
        if self.cabinet.kernel_state() == "idle":
            return self._start(step_mode=True, from_line=None)
        return self._resume(step_mode=True)

    def continue_run(self, session) -> dict:
        return self._resume(step_mode=False)

    # --- the run ----------------------------------------------------------------------------

    def _interpreter(self, from_line: int | None):
        desk = self.programs
        if desk.program is None:
            raise ControllerError("no program loaded: send load_program first")
        try:
            return Interpreter(desk.program, self.cabinet.robot, desk.library, start_line=from_line)
        except ProgramError as exc:
            raise ControllerError(f"cannot start {desk.program_name} at line {from_line}: {exc}") from None

    def _start(self, step_mode: bool, from_line: int | None) -> dict:
        c = self.cabinet
        ready = c.kernel_call("run_prepare", {"fresh": True, "step_mode": step_mode})
        interp = self._interpreter(from_line)
        load = ready.get("load")
        self.feeder = RunFeeder(interp, c.planning, c.robot, np.asarray(ready["q"]), approach=from_line is not None,
                                active_load=Payload.of(load[0], np.asarray(load[1:])) if load else None)
        c.kernel_call("run_start", {"program": self.programs.program_name, "step_mode": step_mode,
                                    "from_line": from_line})
        return {}

    def _resume(self, step_mode: bool) -> dict:
        c = self.cabinet
        ready = c.kernel_call("run_prepare", {"fresh": False, "step_mode": step_mode})
        approach = None
        if ready["interrupted"] and self.feeder is not None:
            approach = self.feeder.plan_approach(np.asarray(ready["q_now"]), np.asarray(ready["q_path"]),
                                                 ready["reduced"])
        c.kernel_call("run_resume", {"run": ready["run"], "approach": approach, "step_mode": step_mode})
        return {}

    def need_steps(self, request: dict) -> None:
        """The kernel asks for the next steps of run ``request['run']``."""
        if self._worker is None:
            self._feed(request)
        else:
            self._worker.submit(self._feed, request)

    def _feed(self, request: dict) -> None:
        feeder, rid = self.feeder, request["run"]
        send = self.cabinet.port.send
        try:
            if feeder is None:
                raise ControllerError("no program is being fed")
            steps, exhausted = feeder.prepare(request["inputs"], request["timed_out"], request["reduced"],
                                              request["step_mode"])
        except (ProgramError, PlanningError, ControllerError) as exc:
            send("run_error", {"run": rid, "text": render(exc)})
            return
        except Exception as exc:   # noqa: BLE001 - the run ends with the reason, the cabinet stays up
            send("run_error", {"run": rid, "text": f"the planner failed: {exc!r}"})
            return
        try:
            send("run_steps", {"run": rid, "steps": steps, "exhausted": exhausted})
        except Exception as exc:   # noqa: BLE001 - e.g. a step that cannot travel: the run ends saying so
            send("run_error", {"run": rid, "text": f"the steps could not be handed to the motion "
                                                  f"kernel ({exc!r}); this is a bug"})

    @property
    def trajectories(self) -> list:
        """Every planned segment of the latest run, in order (for export)."""
        return self.feeder.trajectories if self.feeder is not None else []

    def shutdown(self) -> None:
        if self._worker is not None:
            self._worker.shutdown(wait=False, cancel_futures=True)
