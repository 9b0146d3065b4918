"""The service side of the teaching tools: touch-up, move to a point, tool and frame calibration.

Each handler ``fn(cabinet, session, **args)`` gets arguments the registry validated (see
:mod:`controller.runtime.service.cabinet_commands`, whose handler table they join). The pure work is
:mod:`controller.teach`; what moves goes to the motion kernel already planned: "move to the
point" is a slow joint move the kernel executes like an incremental jog (``jog_path``), so the
enabling switch stops it, T1 caps it and AUTO refuses it, as for a jog.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from controller.errors import CommandError, ControllerError, ProgramError, ProgramErrors
from controller.language.files import read_text
from controller.motion.rotations import matrix_to_pose
from controller.outputs import write_atomic
from controller.planner.requests import MoveC, MoveS
from controller.runtime.kernel.executor import rate_limits
from controller.runtime.service.feeder import _final_target, approach_move
from controller.runtime.service.cabinet_commands import handler, program_path
from controller.teach import calibrate_frame, calibrate_tcp, store, table_path, touch_up, touch_up_target
from controller.teach.reach_line import motion_for_line
from controller.teach.touchup import motion_at

if TYPE_CHECKING:
    from controller.runtime.service.cabinet import VirtualController

#: Most touches one calibration takes (4 are needed for a TCP, 3 for a frame).
MAX_TOUCHES = 16
#: Largest joint value [deg] accepted in a recorded touch.
MAX_JOINT_DEG = 720.0

_DEG = 180.0 / math.pi


def _render(exc: Exception) -> str:
    return exc.render() if hasattr(exc, "render") else str(exc)


def _pose(T: np.ndarray) -> list[float]:
    """A (4, 4) [m] as x, y, z [mm], rx, ry, rz [deg] (the snapshot's pose convention)."""
    p = matrix_to_pose(T)
    return [round(float(v) * 1e3, 4) for v in p[:3]] + [round(float(v) * _DEG, 4) for v in p[3:]]


def _joints(cmd: str, what: str, value) -> np.ndarray:
    """Six finite joint values [deg] from outside as (6,) [rad]; a clear error otherwise."""
    if not isinstance(value, (list, tuple)) or len(value) != 6 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        raise CommandError(f"{cmd}: {what} must be six joint values in degrees (as record_touch "
                           f"gives them), got {str(value)[:60]}")
    q = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(q)) or np.any(np.abs(q) > MAX_JOINT_DEG):
        raise CommandError(f"{cmd}: {what}: joint values must be finite, within ±{MAX_JOINT_DEG:g} deg")
    return np.radians(q)


def _touch_list(cmd: str, value, least: int) -> np.ndarray:
    if not isinstance(value, list) or not least <= len(value) <= MAX_TOUCHES:
        n = len(value) if isinstance(value, list) else type(value).__name__
        raise CommandError(f"{cmd}: 'touches' must be a list of {least} to {MAX_TOUCHES} recorded "
                           f"poses (six joints in degrees each), got {n}")
    return np.array([_joints(cmd, f"touch {i + 1}", v) for i, v in enumerate(value)])


def _flange(c: "VirtualController", q: np.ndarray) -> np.ndarray:
    """world2flange (…, 4, 4) of joints q [rad]."""
    return c.robot.fk(q, tool=np.eye(4))


def _named_tool(c: "VirtualController", cmd: str, name: str | None) -> np.ndarray | None:
    """flange2tcp of a named tool of tools.yaml (None: the robot's own tool)."""
    if name is None:
        return None
    table, errors = c.library.cell_table()
    if errors:
        raise CommandError(f"{cmd}: {table_path(c.programs_dir).name} has errors; fix them first:\n"
                           + "\n".join(_render(e) for e in errors[:5]))
    tool = table.transform("TOOL", name)
    if tool is None:
        known = ", ".join(table.names("TOOL")) or "none"
        raise CommandError(f"{cmd}: no tool {name!r} in {table_path(c.programs_dir).name} (tools: {known})")
    return tool


def _save(c: "VirtualController", cmd: str, kind: str, name: str, transform: np.ndarray) -> dict:
    try:
        entry = store(table_path(c.programs_dir), kind, name, transform)
    except ProgramErrors as exc:
        raise CommandError(f"{cmd}: {kind.lower()} {name} not saved:\n"
                           + "\n".join(_render(e) for e in exc.errors[:5])) from None
    except ProgramError as exc:
        raise CommandError(f"{cmd}: {kind.lower()} {name} not saved: {_render(exc)}") from None
    c.kernel_log(f"{kind.lower()} {entry.name} saved in {table_path(c.programs_dir).name}")
    return {"name": entry.name, "values": list(entry.values), "path": str(table_path(c.programs_dir))}


# --- touch-up and move to the point ------------------------------------------------------------

@handler
def cmd_touch_up(c: "VirtualController", session, program: str, line: int, column: int | None) -> dict:
    path = program_path(c, program, must_exist=True)
    c.kernel_call("may_save", {"name": program})
    q = np.asarray(c.kernel_call("teach_pose", {})["q"], dtype=float)
    text = read_text(path)
    try:
        new_text, entry = touch_up(text, str(path), line, column, q, c.robot, c.library)
    except ProgramError as exc:
        raise CommandError(f"touch_up: {_render(exc)}") from None
    write_atomic(path, new_text)
    if c.program_name == program:          # the loaded program is the file as it is now
        try:
            c.program = c.library.load(program)
        except ProgramError as exc:
            c.kernel_log(f"touch-up: {program} no longer checks clean ({_render(exc)}); fix it and load it again")
    c.kernel_call("forget_cycles", {"name": program})
    point = entry.split("=", 1)[0].strip()
    c.kernel_log(f"touch-up {path.name} line {line}: {entry}")
    return {"point": point, "entry": entry, "path": str(path), "line": line}


def _target_of(c: "VirtualController", program: str, line: int, column: int | None):
    """The motion request at ``line`` of ``program`` (inside loops and branches too: the values a
    run from the start would have there, or the point as taught where it never gets there), the
    target under ``column`` and how it was found ("run" or "taught")."""
    try:
        checked = c.library.load(program)
        found = motion_for_line(checked, c.robot, c.library, line, tuple(c.snapshot()["inputs"]))
    except ProgramError as exc:
        raise CommandError(f"move_to_point: {_render(exc)}") from None
    request = found.request
    targets = [request.via, request.target] if isinstance(request, MoveC) else \
        list(request.points) if isinstance(request, MoveS) else [_final_target(request)]
    index = len(targets) - 1
    if len(targets) > 1 and column is not None:
        columns = [t.column for t in _move_targets(checked, line)]
        before = [i for i, col in enumerate(columns) if col <= column]
        index = min(before[-1] if before else 0, len(targets) - 1)
    return request, targets[index], found.how


def _move_targets(checked, line: int) -> list:
    move = motion_at(checked, line)
    return list(move.targets) if move is not None else []


@handler
def cmd_move_to_point(c: "VirtualController", session, program: str, line: int, column: int | None) -> dict:
    program_path(c, program, must_exist=True)
    try:
        start = c.kernel_call("jog_prepare", {})
    except ControllerError as exc:     # the kernel's reason (mode, enabling, state), said for this command
        raise CommandError(f"move_to_point: {exc}") from None
    request, target, how = _target_of(c, program, line, column)
    q_start = np.asarray(start["q"], dtype=float)
    try:
        traj = c.planning.plan([approach_move(request, target)],
                               q_start, t1=start["reduced"])
    except ControllerError as exc:     # an unreachable point is the operator's to fix
        raise CommandError(f"move_to_point: cannot move to line {line}'s point: {_render(exc)}") from None
    t = np.asarray(traj.t - traj.t[0], dtype=float)
    q = np.asarray(traj.q, dtype=float)
    rate, accel = rate_limits(traj.qd, c.robot.limits.acceleration, c.robot.limits.jerk)
    c.kernel_call("jog_path", {"q_start": q_start, "t": t, "q": q, "rate": rate, "accel": accel,
                               "text": f"move to the point of {program} line {line} (slow approach)"})
    return {"duration": round(float(t[-1]), 4), "joints": [round(float(v) * _DEG, 4) for v in q[-1]],
            "values": how, "message": _VALUES_SAID[how].format(line=line)}


_VALUES_SAID = {"run": "the target as a run from the start has it at line {line}",
                "taught": "the point as taught: a run from the start with the inputs as they are "
                          "never reaches line {line}"}


# --- tool and frame calibration ---------------------------------------------------------------

@handler
def cmd_list_tools(c: "VirtualController", session) -> dict:
    table, errors = c.library.cell_table()
    rows = {kind: [{"name": e.name, "values": list(e.values)} for e in
                   sorted(table.section(kind).values(), key=lambda e: e.name.upper())]
            for kind in ("TOOL", "FRAME")}
    return {"tools": rows["TOOL"], "frames": rows["FRAME"], "errors": [e.as_dict() for e in errors],
            "path": str(table_path(c.programs_dir))}


@handler
def cmd_record_touch(c: "VirtualController", session) -> dict:
    q = np.asarray(c.kernel_call("teach_pose", {})["q"], dtype=float)
    return {"joints": [round(float(v) * _DEG, 6) for v in q], "flange": _pose(_flange(c, q)),
            "tcp": _pose(c.robot.fk(q))}


@handler
def cmd_calibrate_tool(c: "VirtualController", session, touches, z, x, save_as: str | None) -> dict:
    qs = _touch_list("calibrate_tool", touches, 4)
    if (z is None) != (x is None):
        raise CommandError("calibrate_tool: give both 'z' and 'x' (the TCP and Z, X method) or neither")
    extra = {}
    if z is not None:
        extra = {"world2flange_z": _flange(c, _joints("calibrate_tool", "z", z)),
                 "world2flange_x": _flange(c, _joints("calibrate_tool", "x", x))}
    try:
        cal = calibrate_tcp(_flange(c, qs), **extra)
    except ValueError as exc:
        raise CommandError(f"calibrate_tool: {exc}") from None
    out = {"tool": _pose(cal.flange2tcp), "errors_mm": [round(float(e) * 1e3, 4) for e in cal.errors],
           "mean_error_mm": round(cal.mean_error_mm, 4), "max_error_mm": round(cal.max_error_mm, 4),
           "warning": cal.warning, "summary": cal.summary(), "saved": None}
    if save_as is not None:
        out["saved"] = _save(c, "calibrate_tool", "TOOL", save_as, cal.flange2tcp)
    return out


@handler
def cmd_calibrate_frame(c: "VirtualController", session, origin, on_x, in_xy, tool: str | None,
                        save_as: str | None) -> dict:
    flange2tcp = _named_tool(c, "calibrate_frame", tool)
    points = [c.robot.fk(_joints("calibrate_frame", what, v), tool=flange2tcp)[:3, 3]
              for what, v in (("origin", origin), ("on_x", on_x), ("in_xy", in_xy))]
    try:
        cal = calibrate_frame(*points)
    except ValueError as exc:
        raise CommandError(f"calibrate_frame: {exc}") from None
    out = {"frame": _pose(cal.world2frame), "x_distance_mm": round(cal.x_distance * 1e3, 3),
           "y_distance_mm": round(cal.y_distance * 1e3, 3),
           "orthogonality_deg": round(math.degrees(cal.orthogonality), 4),
           "warning": cal.warning, "summary": cal.summary(), "saved": None}
    if save_as is not None:
        out["saved"] = _save(c, "calibrate_frame", "FRAME", save_as, cal.world2frame)
    return out
