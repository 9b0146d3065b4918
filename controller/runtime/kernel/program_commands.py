"""The supervisor's program commands: select a program, start, feed, hold, step back and stop a run.

Methods of :class:`~controller.runtime.kernel.supervisor.MotionSupervisor` (this class is its
part for programs), with the conventions of the kernel's commands: between two cycles, in the
kernel's thread; a refusal raises having changed nothing. Nothing here plans or reads files:
segments arrive planned as :class:`~controller.steps.SegmentStep`.
"""

from __future__ import annotations

import numpy as np

from controller.errors import TransitionError
from controller.runtime.kernel.operating_modes import Mode, check_motion_allowed
from controller.runtime.kernel.run_state import RESUME_TOLERANCE, KernelRun, RunState
from controller.runtime.kernel.states import State
from controller.steps import SegmentStep


class ProgramCommands:
    """Program runs, as part of the motion supervisor (which owns ``run`` and ``program_name``)."""

    def _may_load(self) -> None:
        if self.kernel.machine.state in (State.RUNNING, State.HELD) or self.run_active:
            raise TransitionError("load_program: a program is running or held; stop it first")

    def set_program(self, name: str | None) -> dict:
        self._may_load()
        self.kernel.cycles.abort()
        self.program_name = name
        self.run = None
        return {}

    def forget_cycles(self, name: str) -> dict:
        """The program was changed (saved, touched up): its old cycle times measure another one."""
        self.kernel.cycles.forget(name)
        return {}

    def may_save(self, name: str) -> dict:
        if self.program_name == name and self.run_active:
            raise TransitionError(f"save_program: {name} is running or held; stop it first")
        return {}

    def run_prepare(self, fresh: bool, step_mode: bool = False) -> dict:
        """Before the service builds an interpreter: may the program start (or step on) now.
        Refusals name the operator's command: run, step or continue."""
        k = self.kernel
        action = "step" if step_mode else "run" if fresh else "continue"
        k.machine.require(State.IDLE if fresh else State.HELD, action=action)
        check_motion_allowed(k.mode, k.enabling.state, jog=False)
        run = self.run
        load = k.feedforward.payload
        out = {"q": self.q_cmd.tolist(), "reduced": k.reduced_speed, "run": run.id if run else None,
               "interrupted": bool(run and run.state == RunState.INTERRUPTED),
               # the active load (set_load or the last LOAD run): what moves without a LOAD carry
               "load": [float(load.mass), *map(float, load.cog)] if load else None}
        if run is not None:
            out["q_now"] = np.asarray(k.feedback.position, dtype=float).tolist()
            out["q_path"] = run.path_point().tolist()
        return out

    def run_start(self, program: str, step_mode: bool, from_line: int | None) -> dict:
        k = self.kernel
        k.machine.require(State.IDLE, action="step" if step_mode else "run")
        check_motion_allowed(k.mode, k.enabling.state, jog=False)
        if self.program_name != program:
            raise TransitionError("run: another program was loaded meanwhile; send the command again")
        rid, self._next_run_id = self._next_run_id, self._next_run_id + 1
        self.run = KernelRun(rid, k.io, lambda inputs, timed_out: self._request_steps(rid, inputs, timed_out),
                             k.reduced_speed, step_mode, self.q_cmd)
        self.last_message = None
        self.hold_reason = None
        if from_line is None:
            k.cycles.start(program, k.mode.value)      # a cycle: from the program's first instruction
        else:
            k.cycles.abort()
        where = f" from line {from_line}" if from_line else ""
        k.machine.go(State.RUNNING, f"{'step' if step_mode else 'run'} {program}{where}")
        return {"run": rid}

    def _request_steps(self, run_id: int, inputs: tuple, timed_out: bool) -> None:
        """The run's queue is empty: ask the service side for the next steps."""
        run = self.run
        self.kernel.emit("need_steps", {"run": run_id, "inputs": list(inputs), "timed_out": timed_out,
                                        "reduced": bool(run.reduced) if run else False,
                                        "step_mode": bool(run.step_mode) if run else False})

    def run_steps(self, run: int, steps: list, exhausted: bool) -> dict:
        r = self.run
        if r is not None and r.id == run:
            r.add_steps(steps, exhausted)
        return {}

    def run_error(self, run: int, text: str) -> dict:
        r = self.run
        if r is not None and r.id == run:
            r.fail(text)
        return {}

    def run_resume(self, run: int, approach: SegmentStep | None, step_mode: bool) -> dict:
        """Continue (or step) a held run; ``approach`` returns to the path after a stop off it."""
        k = self.kernel
        k.machine.require(State.HELD, action="step" if step_mode else "continue")
        check_motion_allowed(k.mode, k.enabling.state, jog=False)
        r = self.run
        if r is None or r.id != run:
            raise TransitionError("continue: the program changed meanwhile; send the command again")
        if r.state == RunState.INTERRUPTED and approach is None:
            q_now = np.asarray(k.feedback.position, dtype=float)
            if np.max(np.abs(q_now - r.path_point())) > RESUME_TOLERANCE:
                raise TransitionError("continue: the robot moved off the path meanwhile; send the command again")
        r.resume(approach, step_mode)
        self.hold_reason = None
        k.machine.go(State.RUNNING, f"step {self.program_name} line {r.line}" if step_mode else "continue")
        return {}

    def step_back(self) -> dict:
        """Step back one instruction along the path just executed (T1/T2, a held program)."""
        k = self.kernel
        k.machine.require(State.HELD, action="step_back")
        if k.mode == Mode.AUTO:
            raise TransitionError("step_back: stepping back is a teaching tool of T1 and T2; switch mode")
        check_motion_allowed(k.mode, k.enabling.state, jog=False)
        r = self.run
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
        self.hold_reason = None
        k.machine.go(State.RUNNING, f"step back {self.program_name} to line {line}")
        return {"line": line}

    def hold(self) -> dict:
        k = self.kernel
        if k.machine.state == State.HELD:
            return {}
        k.machine.require(State.RUNNING, action="hold")
        self.run.hold()
        self.hold_reason = "hold"
        k.machine.go(State.HELD, "hold")
        return {}

    def stop_program(self) -> dict:
        """``stop``: abort the program with a controlled stop on the path."""
        k = self.kernel
        state = k.machine.state
        if state not in (State.RUNNING, State.HELD):
            if self.run is not None and state in (State.SERVO_OFF, State.FAULT, State.ESTOP):
                self.drop_interrupted_run()
                return {}
            k.machine.require(State.RUNNING, State.HELD, action="stop")
        self.run.abort()
        k.log("stop: program aborted, stopping on the path")
        return {}
