"""The motion kernel's program commands: select a program, start, feed, hold, step back and stop
a run (see :mod:`controller.runtime.kernel.motion_commands` for the conventions; the handlers join its
table). Nothing here plans or reads files: segments arrive planned as :class:`SegmentStep`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from controller.errors import TransitionError
from controller.runtime.kernel.motion_commands import _reduced, handler
from controller.runtime.kernel.operating_modes import Mode, check_motion_allowed
from controller.runtime.kernel.run_state import RESUME_TOLERANCE, KernelRun, RunState
from controller.runtime.kernel.states import State
from controller.steps import SegmentStep

if TYPE_CHECKING:
    from controller.runtime.kernel.motion_kernel import MotionKernel


# --- programs ---------------------------------------------------------------------------------------

def _may_load(k: "MotionKernel") -> None:
    if k.machine.state in (State.RUNNING, State.HELD) or k.supervisor.run_active:
        raise TransitionError("load_program: a program is running or held; stop it first")


@handler
def cmd_set_program(k: "MotionKernel", name: str | None) -> dict:
    _may_load(k)
    k.cycles.abort()
    k.program_name = name
    k.supervisor.run = None
    return {}


@handler
def cmd_forget_cycles(k: "MotionKernel", name: str) -> dict:
    """The program was changed (saved, touched up): its old cycle times measure another one."""
    k.cycles.forget(name)
    return {}


@handler
def cmd_may_save(k: "MotionKernel", name: str) -> dict:
    if k.program_name == name and k.supervisor.run_active:
        raise TransitionError(f"save_program: {name} is running or held; stop it first")
    return {}


@handler
def cmd_run_prepare(k: "MotionKernel", fresh: bool, step_mode: bool = False) -> dict:
    """Before the service builds an interpreter: may the program start (or step on) now.
    Refusals name the operator's command: run, step or continue."""
    action = "step" if step_mode else "run" if fresh else "continue"
    k.machine.require(State.IDLE if fresh else State.HELD, action=action)
    check_motion_allowed(k.mode, k.enabling.state, jog=False)
    run = k.supervisor.run
    load = k.feedforward.payload
    out = {"q": k.supervisor.q_cmd.tolist(), "reduced": _reduced(k), "run": run.id if run else None,
           "interrupted": bool(run and run.state == RunState.INTERRUPTED),
           # the active load (set_load or the last LOAD run): what moves without a LOAD carry
           "load": [float(load.mass), *map(float, load.cog)] if load else None}
    if run is not None:
        out["q_now"] = np.asarray(k.feedback.position, dtype=float).tolist()
        out["q_path"] = run.path_point().tolist()
    return out


@handler
def cmd_run_start(k: "MotionKernel", program: str, step_mode: bool, from_line: int | None) -> dict:
    k.machine.require(State.IDLE, action="step" if step_mode else "run")
    check_motion_allowed(k.mode, k.enabling.state, jog=False)
    if k.program_name != program:
        raise TransitionError("run: another program was loaded meanwhile; send the command again")
    rid = k.new_run_id()
    k.supervisor.run = KernelRun(rid, k.io, lambda inputs, timed_out: k.request_steps(rid, inputs, timed_out),
                                 _reduced(k), step_mode, k.supervisor.q_cmd)
    k.last_message = None
    k.hold_reason = None
    if from_line is None:
        k.cycles.start(program, k.mode.value)      # a cycle: from the program's first instruction
    else:
        k.cycles.abort()
    where = f" from line {from_line}" if from_line else ""
    k.machine.go(State.RUNNING, f"{'step' if step_mode else 'run'} {program}{where}")
    return {"run": rid}


@handler
def cmd_run_steps(k: "MotionKernel", run: int, steps: list, exhausted: bool) -> dict:
    r = k.supervisor.run
    if r is not None and r.id == run:
        r.add_steps(steps, exhausted)
    return {}


@handler
def cmd_run_error(k: "MotionKernel", run: int, text: str) -> dict:
    r = k.supervisor.run
    if r is not None and r.id == run:
        r.fail(text)
    return {}


@handler
def cmd_run_resume(k: "MotionKernel", run: int, approach: SegmentStep | None, step_mode: bool) -> dict:
    """Continue (or step) a held run; ``approach`` returns to the path after a stop off it."""
    k.machine.require(State.HELD, action="step" if step_mode else "continue")
    check_motion_allowed(k.mode, k.enabling.state, jog=False)
    r = k.supervisor.run
    if r is None or r.id != run:
        raise TransitionError("continue: the program changed meanwhile; send the command again")
    if r.state == RunState.INTERRUPTED and approach is None:
        q_now = np.asarray(k.feedback.position, dtype=float)
        if np.max(np.abs(q_now - r.path_point())) > RESUME_TOLERANCE:
            raise TransitionError("continue: the robot moved off the path meanwhile; send the command again")
    r.resume(approach, step_mode)
    k.hold_reason = None
    k.machine.go(State.RUNNING, f"step {k.program_name} line {r.line}" if step_mode else "continue")
    return {}


@handler
def cmd_step_back(k: "MotionKernel") -> dict:
    """Step back one instruction along the path just executed (T1/T2, a held program)."""
    k.machine.require(State.HELD, action="step_back")
    if k.mode == Mode.AUTO:
        raise TransitionError("step_back: stepping back is a teaching tool of T1 and T2; switch mode")
    check_motion_allowed(k.mode, k.enabling.state, jog=False)
    r = k.supervisor.run
    if r is None or r.state != RunState.HELD:
        state = r.state.value if r is not None else "none"
        raise TransitionError(f"step_back: the program must be held on its path (it is {state}); "
                              "after a stop off the path, continue or step first")
    if r.moving:
        raise TransitionError("step_back: the robot is still stopping on the path; wait until it stands")
    try:
        line = r.step_back()
    except ValueError as exc:
        raise TransitionError(f"step_back: {exc}") from None
    k.hold_reason = None
    k.machine.go(State.RUNNING, f"step back {k.program_name} to line {line}")
    return {"line": line}


@handler
def cmd_hold(k: "MotionKernel") -> dict:
    if k.machine.state == State.HELD:
        return {}
    k.machine.require(State.RUNNING, action="hold")
    k.supervisor.run.hold()
    k.hold_reason = "hold"
    k.machine.go(State.HELD, "hold")
    return {}


@handler
def cmd_stop(k: "MotionKernel") -> dict:
    state = k.machine.state
    run = k.supervisor.run
    if state not in (State.RUNNING, State.HELD):
        if run is not None and state in (State.SERVO_OFF, State.FAULT, State.ESTOP):
            run.state = RunState.STOPPED      # an interrupted program is dropped
            k.cycles.abort()
            return {}
        k.machine.require(State.RUNNING, State.HELD, action="stop")
    run.abort()
    k.log("stop: program aborted, stopping on the path")
    return {}
