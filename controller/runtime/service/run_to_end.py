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
from controller.runtime.kernel.recorder import cycle_tools, measured_tcp
from controller.runtime.service.summary import RunSummary, path_deviation


def _kernel_run(controller):
    """The kernel's program run (lockstep: the kernel is in this process), or None."""
    if controller.clock != "lockstep":
        return None
    return controller.kernel.run


def _timeout_message(controller, timeout: float) -> str:
    """What the program was doing when ``timeout`` ran out (file:line and the awaited input)."""
    run = _kernel_run(controller)
    action = run.awaited if run is not None else None
    if action is not None:
        where, text = f"{action.source.file}:{action.source.line}", action.text
    else:   # realtime: what the snapshot says
        snap = controller.snapshot()
        where = f"{controller.programs.programs_dir / str(snap.get('program'))}.prg:{snap.get('line') or 0}"
        text = snap.get("waiting_for")
    if text:
        m = re.fullmatch(r"\s*DI\[(\d+)\]\s*=\s*(ON|OFF)\s*", text, re.IGNORECASE)
        fix = f"--input {m.group(1)}={m.group(2).upper()}" if m else "--input N=ON"
        return (f"{where}: still waiting for {text} after {timeout:g} s: nothing sets that input; "
                f"give {fix}, a rule in the cell file (--cell), or a TIMEOUT= on the WAIT")
    return f"the program had not ended after {timeout:g} s (at {where}); give a larger --timeout"


def run_to_end(controller, program: str, override: float = 100.0, timeout: float = 3600.0,
               inputs: dict[int, bool] | None = None):
    """Servo on, load and run ``program`` until it ends (or faults); returns (summary, plan).

    ``plan`` is the planned trajectory of the whole run (a planner Trajectory) or None when
    nothing was planned. ``timeout`` is in controller seconds (lockstep) or wall seconds.
    ``inputs`` ({1-based index: state}) are set through the API before the run. Works on both
    clocks: the kernel's recorder is read through its ``recording`` command.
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
        cycles0 = controller.kernel_call("recording")["cycles"]
        controller.kernel_call("recording", {"start": True})
        wall0, t0 = time.perf_counter(), controller.time
        reply = session.command("run")
        if not reply.ok:
            raise ControllerError(f"run: {reply.error}")
        finished = controller.run_until(lambda: controller.kernel_state() not in ("running", "held"), timeout)
        wall = time.perf_counter() - wall0
        controller.kernel_call("recording", {"start": False})
        t_end = controller.time
        timeout_text = None if finished else _timeout_message(controller, timeout)
        rec = controller.kernel_call("recording")
        state = controller.kernel_state()
        if not finished:
            result = "timeout"
        elif state in ("fault", "estop"):
            result = state
        else:
            result = str(controller.snapshot().get("program_state") or "none")
        trajectories = controller.trajectories
        plan = concatenate(trajectories) if trajectories else None
        arrays = rec["arrays"]
        moving = np.isin(arrays["state"], ["running", "held"])
        measured = measured_tcp(controller.robot, trajectories, arrays, moving)[:, :3, 3]
        if plan is not None and len(measured):
            deviation = float(path_deviation(measured, plan.tcp[:, :3, 3]).max())
            tools = cycle_tools(controller.robot, trajectories, arrays["segment"], arrays["sample"])
            tool = tools[-1] if len(tools) else None
            end_error = float(np.linalg.norm(controller.robot.fk(rec["position"], tool)[:3, 3]
                                             - plan.tcp[-1, :3, 3]))
        else:
            deviation, end_error = 0.0, 0.0
        cycles = int(rec["cycles"]) - int(cycles0)
        return RunSummary(
            program=program, result=result, cycle_time=t_end - t0, wall_time=wall,
            cycles=cycles, period=controller.period, loop_time=wall / max(cycles, 1),
            max_following_error=np.asarray(rec["max_following_error"], dtype=float).copy(),
            max_deviation=deviation, end_error=end_error, alarms=rec["alarms"],
            message=timeout_text or rec["message"],
        ), plan
    finally:
        session.close()
