"""The motion kernel's commands: API commands that change motion or safety, and the internal
ones the service side uses to feed a program run or an incremental jog.

Each handler ``fn(kernel, **args)`` runs between two cycles, in the kernel's thread; it either
changes state and returns the reply's data, or raises a :class:`~controller.errors.ControllerError`
whose text is the reply's error, having changed nothing. Nothing here plans, parses or reads
files: what needs that arrives already done (trajectories as :class:`SegmentStep`).
"""

from __future__ import annotations


import os
import sys
from typing import TYPE_CHECKING, Callable

import numpy as np

from controller.errors import CommandError, JogError, TransitionError
from controller.runtime.kernel.executor import TrajectoryExecutor
from controller.runtime.kernel.jog import ContinuousJog, JogSpec
from controller.runtime.kernel.operating_modes import EnablingState, Mode, ModeRules, check_motion_allowed
from controller.runtime.kernel.safety import LATE_WINDOW
from controller.runtime.kernel.states import State

if TYPE_CHECKING:
    from controller.runtime.kernel.motion_kernel import MotionKernel

HANDLERS: dict[str, Callable] = {}


def handler(fn: Callable) -> Callable:
    HANDLERS[fn.__name__.removeprefix("cmd_")] = fn
    return fn


def _reduced(k: "MotionKernel") -> bool:
    return ModeRules.of(k.mode).reduced_speed


# --- drives -------------------------------------------------------------------------------------

@handler
def cmd_servo_on(k: "MotionKernel") -> dict:
    state = k.machine.state
    if state in (State.IDLE, State.HELD, State.JOGGING, State.RUNNING):
        return {}   # already on
    k.machine.require(State.SERVO_OFF, action="servo_on")
    if k.estop_pressed:
        raise TransitionError("servo_on: the E-stop is pressed: release it and reset first")
    fb = k.master.enable()
    if fb is not None and hasattr(fb, "position"):
        k._take_feedback(fb)
    k.hold_while_brakes_open()
    k.supervisor.hold_actual(k.master.feedback.position)
    k.machine.go(State.HELD if k.supervisor.run_active else State.IDLE, "servo on: drives enabled")
    return {}


@handler
def cmd_servo_off(k: "MotionKernel") -> dict:
    if k.machine.state == State.SERVO_OFF:
        return {}
    k.machine.require(State.IDLE, State.HELD, action="servo_off")
    run = k.supervisor.run
    if run is not None and run.moving:
        raise TransitionError("servo_off: the robot is still stopping; wait until it stands")
    k.master.disable()
    k.machine.go(State.SERVO_OFF, "servo off: drives disabled")
    return {}


# --- mode, enabling switch, override --------------------------------------------------------------

@handler
def cmd_set_mode(k: "MotionKernel", mode: str) -> dict:
    new = Mode(mode)
    if new == k.mode:
        return {}
    k.supervisor.stop(f"mode changed from {k.mode} to {new}")
    k.mode = new
    if k.supervisor.run is not None:
        k.supervisor.run.set_reduced(ModeRules.of(new).reduced_speed)
    k.log(f"mode {new}")
    return {}


@handler
def cmd_enabling(k: "MotionKernel", state: str) -> dict:
    new = EnablingState(state)
    was = k.enabling.state
    k.enabling.set(new, k.time)
    k.enabling_reason = None if new == EnablingState.ENABLED else "operator"
    if new != EnablingState.ENABLED and was == EnablingState.ENABLED:
        k.safety.enabling_dropped(f"enabling switch {new}")
    return {}


@handler
def cmd_set_override(k: "MotionKernel", percent: float) -> dict:
    if not 1.0 <= percent <= 100.0:      # (the registry checked it; the motion guards itself too)
        raise CommandError(f"set_override: percent must be within 1..100, got {percent!r}")
    k.override = percent / 100.0
    return {}


# --- jog ------------------------------------------------------------------------------------------

def _jog_allowed(k: "MotionKernel", mode: str) -> None:
    """Jogging starts from idle or from a held program (T1/T2, as a vendor pendant jogs during a
    program stop); a jog already moving takes refreshes."""
    state = k.machine.state
    if state not in (State.IDLE, State.JOGGING, State.HELD):
        k.machine.require(State.IDLE, State.HELD, action="jog")
    check_motion_allowed(k.mode, k.enabling.state, jog=True)
    if mode == "incremental" and state == State.JOGGING:
        raise JogError("jog: the robot is still jogging; wait until it stands")
    if state == State.HELD and k.supervisor.run is not None and k.supervisor.run.moving:
        raise JogError("jog: the held program is still stopping on its path; wait until the robot stands")


def _start_jog(k: "MotionKernel", text: str) -> None:
    if k.machine.state == State.HELD:
        k.supervisor.leave_path_to_jog()
    k.last_message = None
    k.machine.go(State.JOGGING, text)


@handler
def cmd_jog(k: "MotionKernel", frame, axis, direction, speed, tool=None, axes=None, names=None) -> dict:
    """A continuous jog (start, or refresh while the key is held); ``tool`` (4, 4) and ``axes``
    (3, 3) are the active named tool and user frame (``names`` says which, for refreshes)."""
    spec = JogSpec.from_command(frame, axis, direction, speed)
    _jog_allowed(k, "continuous")
    sup = k.supervisor
    state = k.machine.state
    names = tuple(names) if names else (None, None)
    if isinstance(sup.jog, ContinuousJog) and state == State.JOGGING:
        if sup.jog.spec == spec and sup.jog.names == names and not sup.jog.stopping:
            sup.jog.refresh(k.time)
            return {}
        raise JogError(f"jog: still stopping the {sup.jog.spec.describe(k.robot)} jog; "
                       "repeat the command once it stands")
    if state == State.JOGGING:
        raise JogError("jog: an incremental jog is moving; wait for it to end or send jog_stop")
    sup.jog = ContinuousJog(k.robot, spec, sup.q_cmd.copy(), k.time, _reduced(k),
                            tool=None if tool is None else np.asarray(tool, dtype=float),
                            axes=None if axes is None else np.asarray(axes, dtype=float))
    sup.jog.names = names
    _start_jog(k, f"jog {spec.describe(k.robot)} (continuous)")
    return {}


@handler
def cmd_jog_prepare(k: "MotionKernel") -> dict:
    """Before an incremental jog is planned: may it start, and from where."""
    _jog_allowed(k, "incremental")
    return {"q": k.supervisor.q_cmd.tolist(), "reduced": _reduced(k)}


@handler
def cmd_jog_path(k: "MotionKernel", q_start, t, q, rate, accel, text, supervision=None) -> dict:
    """Start a planned incremental jog (from ``jog_prepare``'s ``q``); ``supervision``: six
    collision sensitivities [%] while it moves (load identification: the model does not know
    the load yet), None: the cabinet's."""
    _jog_allowed(k, "incremental")
    if not np.array_equal(k.supervisor.q_cmd, np.asarray(q_start, dtype=float)):
        raise JogError("jog: the robot moved while the step was planned; send it again")
    k.supervisor.jog = TrajectoryExecutor(np.asarray(t), np.asarray(q), None, rate, accel, initial_rate=1.0)
    k.jog_section = None if supervision is None else tuple(float(v) for v in supervision)
    _start_jog(k, text)
    return {}


@handler
def cmd_end_jog_section(k: "MotionKernel") -> dict:
    """The jog's collision sensitivities end (load identification: the load is known now)."""
    k.jog_section = None
    return {}


@handler
def cmd_jog_stop(k: "MotionKernel") -> dict:
    if k.machine.state == State.JOGGING:
        k.supervisor.stop_jog()
    return {}


@handler
def cmd_teach_pose(k: "MotionKernel") -> dict:
    """The joints to store when teaching: the setpoint with servos on, else the actual position."""
    if k.machine.state in (State.RUNNING, State.JOGGING):
        raise TransitionError(f"teach: the robot is moving ({k.machine.state}); teach at rest")
    q = k.supervisor.q_cmd if k.feedback.enabled else np.asarray(k.feedback.position, dtype=float)
    return {"q": np.asarray(q, dtype=float).tolist()}


# --- E-stop, faults, alarms, I/O ----------------------------------------------------------------------

@handler
def cmd_estop(k: "MotionKernel", pressed: bool) -> dict:
    if pressed:
        k.estop_pressed = True
        k.safety.estop()
    else:
        k.estop_pressed = False
        k.log("E-stop released: reset to clear it")
    return {}


@handler
def cmd_reset(k: "MotionKernel") -> dict:
    state = k.machine.state
    if state == State.ESTOP and k.estop_pressed:
        raise TransitionError("reset: the E-stop is still pressed: release it first")
    if state in (State.FAULT, State.ESTOP):
        if k.cell.faults is not None:
            k.cell.faults.clear()
        fb = k.master.fault_reset()
        if fb is not None and hasattr(fb, "position"):
            k._take_feedback(fb)
        k.master.disable()
        k.supervisor.hold_actual(k.master.feedback.position)
        k.safety.drain_master_alarms(stop=False)   # what the stop itself caused is part of this reset
        k.alarms.reset(k.time)
        k.machine.go(State.SERVO_OFF, f"reset after {state}")
    else:
        k.alarms.reset(k.time)
    k.last_message = None
    return {}


@handler
def cmd_ack_alarm(k: "MotionKernel", id: int) -> dict:
    try:
        k.alarms.acknowledge(id, k.time)
    except KeyError:
        raise CommandError(f"ack_alarm: no alarm with id {id}") from None
    return {}


@handler
def cmd_set_input(k: "MotionKernel", index: int, value: bool) -> dict:
    k.io.set_input(index, value)
    return {}


@handler
def cmd_set_load(k: "MotionKernel", mass: float, cx: float = 0.0, cy: float = 0.0, cz: float = 0.0) -> dict:
    k.set_load(mass, (cx, cy, cz))
    return {}


@handler
def cmd_inject_fault(k: "MotionKernel", axis: int, kind: str, force: float = 50.0, direction=None) -> dict:
    if k.cell.faults is None:
        raise CommandError("inject_fault: the drives on this bus are real, not simulated: nothing to inject")
    if kind != "collision":
        k.cell.faults.inject(axis, kind)
        k.log(f"fault injected: {kind} on axis {axis}")
        return {}
    tip = k.active_tool[:3, 3]
    try:                                   # at the active tool's tip: where an obstacle meets it
        k.cell.faults.collide(tip.tolist(), force, direction)
    except (TypeError, ValueError) as exc:
        raise CommandError(f"inject_fault: {exc}") from None
    k.log(f"fault injected: a {force:g} N collision at the active tool's tip "
          f"({', '.join(f'{1e3 * c:.1f}' for c in tip)}) mm on the flange")
    return {}


def collision_info(k: "MotionKernel") -> dict:
    """Collision supervision's settings [%], each axis's static threshold and its whole one in
    the last cycle (the dynamic part included) [N m], and the active tool (what
    ``collision_sensitivity`` and the sensitivity map read)."""
    col = k.collision
    if col is None:
        return {"supervised": False, "tool": k.active_tool.tolist()}
    return {"supervised": True, "cabinet": col.base.tolist(),
            "section": None if col.section is None else col.section.tolist(),
            "in_force": col.sensitivity.tolist(), "thresholds_nm": [round(float(t), 4) for t in col.thresholds],
            "limits_nm": [round(float(t), 4) for t in col.limit],
            "tool": k.active_tool.tolist()}


@handler
def cmd_set_collision_sensitivity(k: "MotionKernel", percent) -> dict:
    if k.collision is None:
        raise CommandError("set_collision_sensitivity: this cell runs the inertia-only plant: no gravity, "
                           "friction or payload to compare the torques with, so no collision supervision; "
                           "start it with --plant dynamics")
    values = percent if isinstance(percent, list) else [percent]
    if len(values) not in (1, 6):
        raise CommandError(f"set_collision_sensitivity: give one percentage for every axis or six, got {len(values)}")
    try:
        k.collision.set_sensitivity(values)
    except (TypeError, ValueError) as exc:
        raise CommandError(f"set_collision_sensitivity: {exc}") from None
    k.log("collision sensitivity: " + ", ".join(f"{n} {v:g} %" for n, v in zip(k.robot.joint_names, k.collision.base)))
    return collision_info(k)


@handler
def cmd_collision_sensitivity(k: "MotionKernel") -> dict:
    return collision_info(k)


# --- sessions, observation ----------------------------------------------------------------------------

@handler
def cmd_control_changed(k: "MotionKernel", control: int | None, lost: str | None) -> dict:
    k.control_id = control
    if lost:
        k.safety.control_lost(lost)
    elif control is not None:
        k.log(f"session {control} has control")
    return {}


@handler
def cmd_monitor_frames(k: "MotionKernel", on: bool) -> dict:
    k.monitor_frames(on)
    return {}


@handler
def cmd_watched(k: "MotionKernel", on: bool) -> dict:
    """Some session listens to state events (``on``), or none: the full state rate, or the
    slow one (internal: the realtime port's hub says so)."""
    k.set_watched(on)
    return {}


@handler
def cmd_refresh_state(k: "MotionKernel") -> dict:
    """Nothing: its reply carries the kernel's present raw state, as every reply does (internal:
    a new session's first snapshot is fresh even while the state came slowly)."""
    return {}


@handler
def cmd_loaded_modules(k: "MotionKernel") -> list[str]:
    """The ``controller`` modules loaded in the kernel's process, sorted (internal: the kernel
    promises never to parse or plan, and loads none of the packages that do)."""
    return sorted(name for name in sys.modules if name == "controller" or name.startswith("controller."))


@handler
def cmd_recording(k: "MotionKernel", start: bool | None = None) -> dict:
    """Start/stop the recorder (``start``) or get what it kept (``None``)."""
    if start is True:
        k.recorder.start()
        return {}
    if start is False:
        k.recorder.stop()
        return {}
    return {"arrays": k.recorder.arrays(), "max_following_error": k.recorder.max_following_error.copy(),
            "cycles": k.master.cycle_count, "alarms": k.alarms.snapshot(), "message": k.last_message,
            "position": np.asarray(k.feedback.position, dtype=float).copy()}


@handler
def cmd_get_statistics(k: "MotionKernel") -> dict:
    from controller.bus.clock import HISTOGRAM_BIN
    clock = k.master.clock
    return {"cycles": k.master.cycle_count, "late_cycles": int(getattr(clock, "late_cycles", 0)),
            "overruns": int(getattr(clock, "overruns", 0)),
            "late_after_work": int(getattr(clock, "late_after_work", 0)),
            "longest_work_ms": [round(v * 1e3, 3) for v in getattr(clock, "longest_work", (0.0, 0.0))],
            "long_works": [int(getattr(clock, "long_works_busy", 0)), int(getattr(clock, "long_works_held", 0))],
            "late_alarm_window": LATE_WINDOW,
            "bin_ms": HISTOGRAM_BIN * 1e3, "jitter_histogram": list(getattr(clock, "histogram", [])),
            "plant_cpu_seconds": float(getattr(k.master, "plant_cpu_seconds", 0.0)), "time": k.time,
            "gc": k.collector_pauses.as_dict() if k.collector_pauses is not None else None,
            "slowest_commands": k.command_times.slowest(), "pid": os.getpid()}
