"""The teaching tools of the service side: teach and touch up points, move to a point, jog with
named tools and frames, tool and frame calibration.

:class:`TeachDesk`'s methods are these commands of the command table; the arguments come
validated by it. The pure work is :mod:`controller.teach`; what moves goes to the motion kernel
already planned: "move to the point" is a slow joint move the kernel executes like an
incremental jog (``jog_path``), so the enabling switch stops it, T1 caps it and AUTO refuses
it, as for a jog; a continuous jog goes to the kernel with its named tool and frame resolved.
"""

from __future__ import annotations

import math

import numpy as np

from controller.errors import CommandError, ControllerError, ProgramError, ProgramErrors
from controller.language.files import read_text, teach_point
from controller.motion.rotations import matrix_to_pose
from controller.outputs import write_atomic
from controller.planner.requests import MoveC, MoveS
from controller.runtime.kernel.executor import rate_limits
from controller.runtime.kernel.jog import JogSpec, incremental_path
from controller.runtime.service.feeder import approach_move, final_target
from controller.runtime.service.program_desk import render as _render
from controller.teach import calibrate_frame, calibrate_tcp, store, table_path, touch_up
from controller.teach.reach_line import motion_for_line
from controller.teach.touchup import motion_at

#: Most touches one calibration takes (4 are needed for a TCP, 3 for a frame).
MAX_TOUCHES = 16
#: Largest joint value [deg] accepted in a recorded touch.
MAX_JOINT_DEG = 720.0

_DEG = 180.0 / math.pi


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





def _move_targets(checked, line: int) -> list:
    move = motion_at(checked, line)
    return list(move.targets) if move is not None else []























#: What a move to point's reply says about where its target's values came from.
_VALUES_SAID = {"run": "the target as a run from the start has it at line {line}",
                "taught": "the point as taught: a run from the start with the inputs as they are "
                          "never reaches line {line}"}

class TeachDesk:
    """The teaching commands (see the module docstring).

    Parameters
    ----------
    cabinet : the VirtualController (its robot, period, planner, kernel port and log).
    programs : its :class:`~controller.runtime.service.program_desk.ProgramDesk` (files, tools.yaml).
    """

    def __init__(self, cabinet, programs):
        self.cabinet = cabinet
        self.programs = programs

    def _flange(self, q: np.ndarray) -> np.ndarray:
        """world2flange (…, 4, 4) of joints q [rad]."""
        c = self.cabinet
        return c.robot.fk(q, tool=np.eye(4))

    def _named_tool(self, cmd: str, name: str | None) -> np.ndarray | None:
        """flange2tcp of a named tool of tools.yaml (None: the robot's own tool)."""
        if name is None:
            return None
        table, errors = self.programs.library.cell_table()
        if errors:
            raise CommandError(f"{cmd}: {table_path(self.programs.programs_dir).name} has errors; fix them first:\n"
                               + "\n".join(_render(e) for e in errors[:5]))
        tool = table.transform("TOOL", name)
        if tool is None:
            known = ", ".join(table.names("TOOL")) or "none"
            raise CommandError(f"{cmd}: no tool {name!r} in {table_path(self.programs.programs_dir).name} (tools: {known})")
        return tool

    def _save(self, cmd: str, kind: str, name: str, transform: np.ndarray) -> dict:
        c = self.cabinet
        try:
            entry = store(table_path(self.programs.programs_dir), kind, name, transform)
        except ProgramErrors as exc:
            raise CommandError(f"{cmd}: {kind.lower()} {name} not saved:\n"
                               + "\n".join(_render(e) for e in exc.errors[:5])) from None
        except ProgramError as exc:
            raise CommandError(f"{cmd}: {kind.lower()} {name} not saved: {_render(exc)}") from None
        c.kernel_log(f"{kind.lower()} {entry.name} saved in {table_path(self.programs.programs_dir).name}")
        return {"name": entry.name, "values": list(entry.values), "path": str(table_path(self.programs.programs_dir))}

    # --- touch-up and move to the point ------------------------------------------------------------

    def touch_up(self, session, program: str, line: int, column: int | None) -> dict:
        c = self.cabinet
        path = self.programs.path(program, must_exist=True)
        c.kernel_call("may_save", {"name": program})
        q = np.asarray(c.kernel_call("teach_pose", {})["q"], dtype=float)
        text = read_text(path)
        try:
            new_text, entry = touch_up(text, str(path), line, column, q, c.robot, self.programs.library)
        except ProgramError as exc:
            raise CommandError(f"touch_up: {_render(exc)}") from None
        write_atomic(path, new_text)
        self.programs.reload_if_loaded(program, "touch-up")   # the loaded program is the file as it is now
        c.kernel_call("forget_cycles", {"name": program})
        point = entry.split("=", 1)[0].strip()
        c.kernel_log(f"touch-up {path.name} line {line}: {entry}")
        return {"point": point, "entry": entry, "path": str(path), "line": line}

    def _target_of(self, program: str, line: int, column: int | None):
        """The motion request at ``line`` of ``program`` (inside loops and branches too: the values a
        run from the start would have there, or the point as taught where it never gets there), the
        target under ``column`` and how it was found ("run" or "taught")."""
        c = self.cabinet
        try:
            checked = self.programs.library.load(program)
            found = motion_for_line(checked, c.robot, self.programs.library, line, tuple(c.snapshot()["inputs"]))
        except ProgramError as exc:
            raise CommandError(f"move_to_point: {_render(exc)}") from None
        request = found.request
        targets = [request.via, request.target] if isinstance(request, MoveC) else \
            list(request.points) if isinstance(request, MoveS) else [final_target(request)]
        index = len(targets) - 1
        if len(targets) > 1 and column is not None:
            columns = [t.column for t in _move_targets(checked, line)]
            before = [i for i, col in enumerate(columns) if col <= column]
            index = min(before[-1] if before else 0, len(targets) - 1)
        return request, targets[index], found.how

    def move_to_point(self, session, program: str, line: int, column: int | None) -> dict:
        c = self.cabinet
        self.programs.path(program, must_exist=True)
        try:
            start = c.kernel_call("jog_prepare", {})
        except ControllerError as exc:     # the kernel's reason (mode, enabling, state), said for this command
            raise CommandError(f"move_to_point: {exc}") from None
        request, target, how = self._target_of(program, line, column)
        q_start = np.asarray(start["q"], dtype=float)
        try:
            traj = c.planning.plan([approach_move(request, target)], q_start, t1=start["reduced"])
        except ControllerError as exc:     # an unreachable point is the operator's to fix
            raise CommandError(f"move_to_point: cannot move to line {line}'s point: {_render(exc)}") from None
        t = np.asarray(traj.t - traj.t[0], dtype=float)
        q = np.asarray(traj.q, dtype=float)
        rate, accel = rate_limits(traj.qd, c.robot.limits.acceleration, c.robot.limits.jerk)
        c.kernel_call("jog_path", {"q_start": q_start, "t": t, "q": q, "rate": rate, "accel": accel,
                                   "text": f"move to the point of {program} line {line} (slow approach)"})
        return {"duration": round(float(t[-1]), 4), "joints": [round(float(v) * _DEG, 4) for v in q[-1]],
                "values": how, "message": _VALUES_SAID[how].format(line=line)}

    # --- tool and frame calibration ---------------------------------------------------------------

    def list_tools(self, session) -> dict:
        table, errors = self.programs.library.cell_table()
        rows = {kind: [{"name": e.name, "values": list(e.values)} for e in
                       sorted(table.section(kind).values(), key=lambda e: e.name.upper())]
                for kind in ("TOOL", "FRAME")}
        return {"tools": rows["TOOL"], "frames": rows["FRAME"], "errors": [e.as_dict() for e in errors],
                "path": str(table_path(self.programs.programs_dir))}

    def record_touch(self, session) -> dict:
        c = self.cabinet
        q = np.asarray(c.kernel_call("teach_pose", {})["q"], dtype=float)
        return {"joints": [round(float(v) * _DEG, 6) for v in q], "flange": _pose(self._flange(q)),
                "tcp": _pose(c.robot.fk(q))}

    def calibrate_tool(self, session, touches, z, x, save_as: str | None) -> dict:
        qs = _touch_list("calibrate_tool", touches, 4)
        if (z is None) != (x is None):
            raise CommandError("calibrate_tool: give both 'z' and 'x' (the TCP and Z, X method) or neither")
        extra = {}
        if z is not None:
            extra = {"world2flange_z": self._flange(_joints("calibrate_tool", "z", z)),
                     "world2flange_x": self._flange(_joints("calibrate_tool", "x", x))}
        try:
            cal = calibrate_tcp(self._flange(qs), **extra)
        except ValueError as exc:
            raise CommandError(f"calibrate_tool: {exc}") from None
        out = {"tool": _pose(cal.flange2tcp), "errors_mm": [round(float(e) * 1e3, 4) for e in cal.errors],
               "mean_error_mm": round(cal.mean_error_mm, 4), "max_error_mm": round(cal.max_error_mm, 4),
               "tcp_sigma_mm": [round(float(v) * 1e3, 4) for v in cal.tip_sigma],
               "tcp_uncertainty_mm": round(cal.tip_uncertainty_mm, 4), "warning": cal.warning, "summary": cal.summary(), "saved": None}
        if save_as is not None:
            out["saved"] = self._save("calibrate_tool", "TOOL", save_as, cal.flange2tcp)
        return out

    def calibrate_frame(self, session, origin, on_x, in_xy, tool: str | None, save_as: str | None) -> dict:
        c = self.cabinet
        flange2tcp = self._named_tool("calibrate_frame", tool)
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
            out["saved"] = self._save("calibrate_frame", "FRAME", save_as, cal.world2frame)
        return out

    def teach(self, session, program: str, point: str) -> dict:
        c = self.cabinet
        q = np.asarray(c.kernel_call("teach_pose", {})["q"], dtype=float)
        path = self.programs.path(program, must_exist=True)
        try:
            entry = teach_point(path, point, q, c.robot)
        except OSError as exc:
            raise CommandError(f"teach: cannot write {path.parent}: {exc.strerror or exc}; give the "
                               "cabinet a programs folder you may write") from None
        c.kernel_log(f"taught {point} in {path.name}: {entry}")
        return {"entry": entry, "path": str(path)}

    def jog(self, session, frame, axis, direction, mode, step, speed, tool, user_frame) -> dict:
        c = self.cabinet
        flange2tcp, world2frame = self._jog_tool_frame(tool, user_frame)
        axes = None if world2frame is None else world2frame[:3, :3]
        if mode == "continuous":
            return c.kernel_call("jog_continuous", {"frame": frame, "axis": axis, "direction": direction, "speed": speed,
                                         "tool": flange2tcp, "axes": axes, "names": [tool, user_frame]})
        spec = JogSpec.from_command(frame, axis, direction, speed)
        start = c.kernel_call("jog_prepare", {})
        q_start = np.asarray(start["q"], dtype=float)
        t, q = incremental_path(c.robot, spec, q_start, step, c.period, start["reduced"], tool=flange2tcp, axes=axes)
        qd = np.gradient(q, c.period, axis=0) if len(q) > 1 else np.zeros_like(q)
        rate, accel = rate_limits(qd, c.robot.limits.acceleration, c.robot.limits.jerk)
        return c.kernel_call("jog_path", {"q_start": q_start, "t": t, "q": q, "rate": rate, "accel": accel,
                                          "text": f"jog {spec.describe(c.robot)} by {step:g} (incremental)"})

    def _jog_tool_frame(self, tool: str | None, user_frame: str | None):
        """The (4, 4) of a jog's named tool and user frame (tools.yaml), None for the robot's own
        tool and the world."""
        if tool is None and user_frame is None:
            return None, None
        table, errors = self.programs.library.cell_table()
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
