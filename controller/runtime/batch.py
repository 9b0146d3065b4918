"""Run one program end to end on a cabinet, as ``controller run`` and the benchmarks do.

The program runs in AUTO (no enabling switch) through the cabinet's own API, exactly as a
pendant would start it; the recorder keeps every cycle, from which the summary is computed.
The measured path is the TCP of the drives' actual positions under the tool the program had
active at each instant (its TOOL), in world coordinates like the planned path (a FRAME only
changes where the targets are, not the world path).
"""

from __future__ import annotations

import re
import time

import numpy as np

from controller.errors import ControllerError
from controller.planner import concatenate
from controller.runtime.states import State
from controller.runtime.summary import RunSummary, path_deviation


def _timeout_message(controller, timeout: float) -> str:
    """What the program was doing when ``timeout`` ran out (file:line and the awaited input)."""
    run = controller.run
    cur = getattr(run, "current", None) if run is not None else None
    action = getattr(cur, "action", None)
    if action is not None and hasattr(action, "condition"):
        src = action.source
        m = re.fullmatch(r"\s*DI\[(\d+)\]\s*=\s*(ON|OFF)\s*", action.text, re.IGNORECASE)
        fix = f"--input {m.group(1)}={m.group(2).upper()}" if m else "--input N=ON"
        return (f"{src.file}:{src.line}: still waiting for {action.text} after {timeout:g} s: "
                f"nothing sets that input; give {fix}, a rule in the cell file (--cell), "
                "or a TIMEOUT= on the WAIT")
    line = f" at line {run.line}" if run is not None and run.line else ""
    return f"the program had not ended after {timeout:g} s{line}; give a larger --timeout"


def run_to_end(controller, program: str, override: float = 100.0, timeout: float = 3600.0,
               inputs: dict[int, bool] | None = None):
    """Servo on, load and run ``program`` until it ends (or faults); returns (summary, plan).

    ``plan`` is the planned trajectory of the whole run (a planner Trajectory) or None when
    nothing was planned. ``timeout`` is in controller seconds (lockstep) or wall seconds.
    ``inputs`` ({1-based index: state}) are set through the API before the run.
    """
    session = controller.connect()
    try:
        steps = [("take_control", {}), ("servo_on", {}), ("set_mode", {"mode": "AUTO"}),
                 ("set_override", {"percent": float(override)})]
        steps += [("set_input", {"index": int(i), "value": bool(v)}) for i, v in (inputs or {}).items()]
        steps.append(("load_program", {"program": program}))
        for name, args in steps:
            reply = session.command(name, **args)
            if not reply.ok:
                error = str(reply.error)
                raise ControllerError(error if error.startswith(name) else f"{name}: {error}")
        controller.recorder.start()
        wall0, t0 = time.perf_counter(), controller.time
        cycles0 = controller.master.cycle_count
        reply = session.command("run")
        if not reply.ok:
            raise ControllerError(f"run: {reply.error}")
        finished = controller.run_until(lambda: controller.machine.state not in (State.RUNNING, State.HELD), timeout)
        wall = time.perf_counter() - wall0
        controller.recorder.stop()
        state = controller.machine.state
        message = controller.last_message
        if not finished:
            result = "timeout"
            message = _timeout_message(controller, timeout)
        elif state == State.FAULT:
            result = "fault"
        elif state == State.ESTOP:
            result = "estop"
        else:
            result = controller.program_state
        trajectories = controller.trajectories
        plan = concatenate(trajectories) if trajectories else None
        rec = controller.recorder.arrays()
        moving = np.isin(rec["state"], ["running", "held"])
        measured = controller.recorder.measured_tcp(controller.robot, moving)[:, :3, 3]
        if plan is not None and len(measured):
            deviation = float(path_deviation(measured, plan.tcp[:, :3, 3]).max())
            tool = controller.recorder.tools(controller.robot)[-1]
            end_error = float(np.linalg.norm(controller.robot.fk(controller.feedback.position, tool)[:3, 3]
                                             - plan.tcp[-1, :3, 3]))
        else:
            deviation, end_error = 0.0, 0.0
        cycles = controller.master.cycle_count - cycles0
        return RunSummary(
            program=program, result=result, cycle_time=controller.time - t0, wall_time=wall,
            cycles=cycles, period=controller.period, loop_time=wall / max(cycles, 1),
            max_following_error=controller.recorder.max_following_error.copy(),
            max_deviation=deviation, end_error=end_error, alarms=controller.alarms.snapshot(),
            message=message,
        ), plan
    finally:
        session.close()
