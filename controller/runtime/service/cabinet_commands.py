"""The commands the service side answers itself: control, files, checking, and the slow halves
of jog, run, step and continue (interpreter, IK, planning) before the kernel takes over.

Each handler ``fn(cabinet, session, **args)`` gets arguments the registry validated. What it
asks of the motion kernel goes through ``cabinet.kernel_call`` (a command between two cycles);
nothing here runs inside a cycle, so nothing here can delay one.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable

import numpy as np

from controller.errors import CommandError, ProgramError
from controller.language import check_text
from controller.language.files import read_text, teach_point, write_atomic
from controller.language.names import name_problem
from controller.runtime.kernel.executor import rate_limits
from controller.runtime.kernel.jog import JogSpec, incremental_path

if TYPE_CHECKING:
    from controller.runtime.service.cabinet import VirtualController

HANDLERS: dict[str, Callable] = {}

def handler(fn: Callable) -> Callable:
    HANDLERS[fn.__name__.removeprefix("cmd_")] = fn
    return fn


def program_path(c: "VirtualController", name: str, must_exist: bool):
    problem = name_problem(name, "program")       # the language's one rule for names
    if problem is not None:
        raise CommandError(f"program name is not valid: {problem} (give the name without folder or .prg)")
    path = c.library.path(name) or (c.programs_dir / f"{name}.prg")
    if must_exist and not path.exists():
        known = ", ".join(c.library.names()) or "none"
        raise CommandError(f"no program {name!r} in {c.programs_dir} (programs: {known})")
    return path


# --- control and observation ----------------------------------------------------------------------

@handler
def cmd_take_control(c: "VirtualController", session, force: bool) -> dict:
    c.hub.take(session, force)
    c.kernel_call("control_changed", {"control": session.id, "lost": None})
    return {"session": session.id}


@handler
def cmd_release_control(c: "VirtualController", session, force: bool) -> dict:
    c.hub.release(session)
    return {}


@handler
def cmd_get_state(c: "VirtualController", session) -> dict:
    return c.snapshot()


@handler
def cmd_get_robot(c: "VirtualController", session) -> dict:
    from controller.motion.rotations import matrix_to_pose
    r = c.robot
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
        "period": c.period,
    }


@handler
def cmd_collision_map(c: "VirtualController", session) -> dict:
    """The sensitivity map (:mod:`controller.robot.sensitivity`) at the joints of the present
    state, with the kernel's thresholds of the last cycle (the dynamic part included: "now") and
    its active tool: worked out here, on the service side, never in the cyclic task."""
    from controller.robot.sensitivity import sensitivity_map

    info = c.kernel_call("collision_sensitivity")
    if not info["supervised"]:
        raise CommandError("collision_map: this cell runs the inertia-only plant, which has no collision "
                           "supervision; start it with --plant dynamics")
    q = np.radians(np.asarray(c.snapshot()["joints"], dtype=float))
    out = sensitivity_map(c.robot, q, np.asarray(info["limits_nm"]), np.asarray(info["tool"])).as_dict()
    out["in_force"] = info["in_force"]
    return out


@handler
def cmd_monitor_frames(c: "VirtualController", session, on: bool) -> dict:
    c.hub.set_monitor(session, on)
    return {}


# --- program files -------------------------------------------------------------------------------------

@handler
def cmd_list_programs(c: "VirtualController", session) -> dict:
    return {"programs": c.library.names(), "folder": str(c.programs_dir.resolve())}


def write_program(c: "VirtualController", path, text: str, what: str) -> None:
    """Save atomically; a folder that cannot be written is a refusal naming it, not a bug."""
    try:
        c.programs_dir.mkdir(parents=True, exist_ok=True)
        write_atomic(path, text)
    except OSError as exc:
        raise CommandError(f"{what}: cannot write {path.parent}: {exc.strerror or exc}; give the "
                           "pendant or the cabinet a programs folder you may write") from None


@handler
def cmd_read_program(c: "VirtualController", session, program: str) -> dict:
    path = program_path(c, program, must_exist=True)
    return {"text": read_text(path), "path": str(path)}


@handler
def cmd_save_program(c: "VirtualController", session, program: str, text: str) -> dict:
    path = program_path(c, program, must_exist=False)
    c.kernel_call("may_save", {"name": program})
    _, errors = check_text(text, str(path), c.robot, c.library)   # check first: a crash saves nothing
    write_program(c, path, text, "save_program")
    c.kernel_call("forget_cycles", {"name": program})
    return {"path": str(path), "errors": [e.as_dict() for e in errors]}


@handler
def cmd_check_program(c: "VirtualController", session, program: str | None, text: str | None) -> dict:
    if program is not None:
        path = program_path(c, program, must_exist=True)
        text, file = read_text(path), str(path)
    else:
        file = "<text>"
    _, errors = check_text(text, file, c.robot, c.library)
    return {"errors": [e.as_dict() for e in errors]}


@handler
def cmd_load_program(c: "VirtualController", session, program: str) -> dict:
    path = program_path(c, program, must_exist=True)
    try:
        checked = c.library.load(program)          # parse and check, once
    except ProgramError as exc:
        render = exc.render() if hasattr(exc, "render") else str(exc)
        raise CommandError(f"load_program: {program} has errors; fix them first:\n{render}") from None
    c.kernel_call("set_program", {"name": program})
    c.program, c.program_name = checked, program
    c.kernel_log(f"program {program} loaded")
    text = read_text(path)
    return {"program": program, "path": str(path), "text": text,
            "points": sorted(getattr(checked, "points", {}) or {})}


@handler
def cmd_teach(c: "VirtualController", session, program: str, point: str) -> dict:
    q = np.asarray(c.kernel_call("teach_pose", {})["q"], dtype=float)
    path = program_path(c, program, must_exist=True)
    try:
        entry = teach_point(path, point, q, c.robot)
    except OSError as exc:
        raise CommandError(f"teach: cannot write {path.parent}: {exc.strerror or exc}; give the "
                           "cabinet a programs folder you may write") from None
    c.kernel_log(f"taught {point} in {path.name}: {entry}")
    return {"entry": entry, "path": str(path)}


# --- the slow halves of motion commands ------------------------------------------------------------

@handler
def cmd_jog(c: "VirtualController", session, frame, axis, direction, mode, step, speed, tool, user_frame) -> dict:
    flange2tcp, world2frame = _jog_tool_frame(c, tool, user_frame)
    axes = None if world2frame is None else world2frame[:3, :3]
    if mode == "continuous":
        return c.kernel_call("jog", {"frame": frame, "axis": axis, "direction": direction, "speed": speed,
                                     "tool": flange2tcp, "axes": axes, "names": [tool, user_frame]})
    spec = JogSpec.from_command(frame, axis, direction, speed)
    start = c.kernel_call("jog_prepare", {})
    q_start = np.asarray(start["q"], dtype=float)
    t, q = incremental_path(c.robot, spec, q_start, step, c.period, start["reduced"], tool=flange2tcp, axes=axes)
    qd = np.gradient(q, c.period, axis=0) if len(q) > 1 else np.zeros_like(q)
    rate, accel = rate_limits(qd, c.robot.limits.acceleration, c.robot.limits.jerk)
    return c.kernel_call("jog_path", {"q_start": q_start, "t": t, "q": q, "rate": rate, "accel": accel,
                                      "text": f"jog {spec.describe(c.robot)} by {step:g} (incremental)"})


def _jog_tool_frame(c: "VirtualController", tool: str | None, user_frame: str | None):
    """The (4, 4) of a jog's named tool and user frame (tools.yaml), None for the robot's own
    tool and the world."""
    if tool is None and user_frame is None:
        return None, None
    table, errors = c.library.cell_table()
    if errors:
        raise CommandError("jog: tools.yaml has errors; fix them first: " + str(errors[0]))
    out = []
    for kind, name in (("TOOL", tool), ("FRAME", user_frame)):
        matrix = None if name is None else table.transform(kind, name)
        if name is not None and matrix is None:
            known = ", ".join(table.names(kind)) or "none"
            raise CommandError(f"jog: no {kind.lower()} {name!r} in tools.yaml ({kind.lower()}s: {known})")
        out.append(matrix)
    return out[0], out[1]


@handler
def cmd_run(c: "VirtualController", session, from_line: int | None) -> dict:
    return c.start_run(step_mode=False, from_line=from_line)


@handler
def cmd_step(c: "VirtualController", session) -> dict:
    state = c.kernel_state()
    if state == "idle":
        return c.start_run(step_mode=True, from_line=None)
    return c.resume_run(step_mode=True)


@handler
def cmd_continue(c: "VirtualController", session) -> dict:
    return c.resume_run(step_mode=False)
