"""Run one program end to end on a cabinet, as ``controller run`` and the benchmarks do.

The program runs in AUTO (no enabling switch) through the cabinet's own API, exactly as a
pendant would start it; the recorder keeps every cycle, from which the summary is computed.
"""

from __future__ import annotations

import time

import numpy as np

from controller.errors import ControllerError
from controller.planner import concatenate
from controller.runtime.states import State
from controller.runtime.summary import RunSummary, path_deviation


def run_to_end(controller, program: str, override: float = 100.0, timeout: float = 3600.0):
    """Servo on, load and run ``program`` until it ends (or faults); returns (summary, plan).

    ``plan`` is the planned trajectory of the whole run (a planner Trajectory) or None when
    nothing was planned. ``timeout`` is in controller seconds (lockstep) or wall seconds.
    """
    session = controller.connect()
    try:
        for name, args in (("take_control", {}), ("servo_on", {}), ("set_mode", {"mode": "AUTO"}),
                           ("set_override", {"percent": float(override)}), ("load_program", {"program": program})):
            reply = session.command(name, **args)
            if not reply.ok:
                raise ControllerError(f"{name}: {reply.error}")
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
        if not finished:
            result = "timeout"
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
        measured = controller.robot.fk(rec["position"][moving])[:, :3, 3] if moving.any() else np.zeros((0, 3))
        if plan is not None and len(measured):
            deviation = float(path_deviation(measured, plan.tcp[:, :3, 3]).max())
            end_error = float(np.linalg.norm(controller.robot.fk(controller.feedback.position)[:3, 3]
                                             - plan.tcp[-1, :3, 3]))
        else:
            deviation, end_error = 0.0, 0.0
        cycles = controller.master.cycle_count - cycles0
        return RunSummary(
            program=program, result=result, cycle_time=controller.time - t0, wall_time=wall,
            cycles=cycles, period=controller.period, loop_time=wall / max(cycles, 1),
            max_following_error=controller.recorder.max_following_error.copy(),
            max_deviation=deviation, end_error=end_error, alarms=controller.alarms.snapshot(),
            message=controller.last_message,
        ), plan
    finally:
        session.close()
