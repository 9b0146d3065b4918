"""The command registry: every API command declared once, with its arguments and its side.

A :class:`CommandSpec` says a command's name, whether it needs control, its argument schema, a
cross-argument check, where it runs (``"kernel"``: in the motion kernel, between two cycles;
``"service"``: in the cabinet's service side, where files, the checker, the interpreter and the
planner live), its handler (``"owner.method"``: a method of the object that owns what it
changes, bound by each side at start-up with :func:`handlers`) and a one-line description.
:data:`TABLE` holds every command, the API's (:data:`COMMANDS`) and the internal ones the
service side sends the kernel. Validation (:func:`validate`), the command table of docs/api.md
(:func:`markdown_table`) and the client's typed methods
(:mod:`controller.runtime.wire.client_commands`) come from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

from controller.errors import CommandError
from controller.runtime.wire.frame_filter import MAX_FILTER_TEXT, MAX_ROWS, FrameFilter

_MISSING = object()


@dataclass(frozen=True)
class Arg:
    """One argument: its type, default (required when absent), allowed values or range."""

    kind: type | tuple[type, ...]
    default: Any = _MISSING
    choices: tuple | None = None
    low: float | None = None
    high: float | None = None
    nullable: bool = False
    max_length: int | None = None
    doc: str = ""

    def check(self, cmd: str, name: str, value: Any) -> Any:
        if value is None and self.nullable:
            return None
        kinds = self.kind if isinstance(self.kind, tuple) else (self.kind,)
        ok = isinstance(value, kinds) and not (isinstance(value, bool) and bool not in kinds)
        if not ok and float in kinds and isinstance(value, int) and not isinstance(value, bool):
            if abs(value) > 1e300:
                raise CommandError(f"{cmd}: argument '{name}' is too large, got a {len(str(value))}-digit number")
            value, ok = float(value), True
        if not ok:
            want = " or ".join(k.__name__ for k in kinds) + (" or null" if self.nullable else "")
            shown = repr(value) if not isinstance(value, (str, list, dict)) or len(value) < 40 else type(value).__name__
            raise CommandError(f"{cmd}: argument '{name}' must be {want}, got {shown}")
        if isinstance(value, float) and not math.isfinite(value):
            raise CommandError(f"{cmd}: argument '{name}' must be a finite number, got {value!r}")
        if isinstance(value, str) and self.max_length is not None and len(value) > self.max_length:
            raise CommandError(f"{cmd}: argument '{name}' is {len(value)} characters long; "
                               f"at most {self.max_length} are allowed")
        if self.choices is not None and value not in self.choices:
            allowed = ", ".join(repr(c) for c in self.choices)
            raise CommandError(f"{cmd}: argument '{name}' must be one of {allowed}, got {value!r}")
        if isinstance(value, (int, float)) and not isinstance(value, bool) and (
                self.low is not None and value < self.low or self.high is not None and value > self.high):
            raise CommandError(f"{cmd}: argument '{name}' must be within {self.low:g}..{self.high:g}, got {value!r}")
        return value

    def describe(self) -> str:
        kinds = self.kind if isinstance(self.kind, tuple) else (self.kind,)
        text = " | ".join(k.__name__ for k in kinds)
        if self.choices is not None:
            text = " \\| ".join(f'"{c}"' if isinstance(c, str) else str(c) for c in self.choices)
        elif self.low is not None and self.high is not None:
            text += f" {self.low:g}..{self.high:g}"
        if self.nullable:
            text += " \\| null"
        if self.default is not _MISSING:
            text += f" = {self.default!r}".replace("'", '"').replace("None", "null").replace("False", "false")
        return text


@dataclass(frozen=True)
class CommandSpec:
    """One command: of the API, or internal (the service side's requests to the kernel)."""

    name: str
    needs_control: bool
    side: str                                  # "kernel" or "service"
    doc: str
    args: dict[str, Arg] = field(default_factory=dict)
    check: Callable[[dict], None] | None = None
    handler: str = ""                          # "owner.method": who answers it, on its side
    internal: bool = False                     # between service and kernel only, never a client's


# Limits at the API's edge (docs/api.md): names and texts.
MAX_PROGRAM_TEXT = 2 * 1024 * 1024      # characters of one program text
MAX_NAME = 64                           # characters of a program or point name

CARTESIAN_AXES = ("x", "y", "z", "rx", "ry", "rz")
FAULT_KINDS = ("following_error", "encoder", "overcurrent", "brake", "collision", "silence", "heartbeat")


def _check_jog(a: dict) -> None:
    if a["frame"] == "joint":
        if isinstance(a["axis"], bool) or not isinstance(a["axis"], int) or not 1 <= a["axis"] <= 6:
            raise CommandError(f"jog: frame 'joint' needs axis 1..6, got {a['axis']!r}")
    elif a["axis"] not in CARTESIAN_AXES:
        raise CommandError(f"jog: frame {a['frame']!r} needs axis one of {', '.join(CARTESIAN_AXES)}, "
                           f"got {a['axis']!r}")
    if a["direction"] not in (1, -1):
        raise CommandError(f"jog: argument 'direction' must be +1 or -1, got {a['direction']!r}")
    if a["mode"] == "incremental" and a["step"] is None:
        raise CommandError("jog: mode 'incremental' needs 'step' (0.01..10 mm or deg)")


def _check_frame_filter(a: dict) -> None:
    try:
        FrameFilter.parse(a["filter"])
    except ValueError as exc:
        raise CommandError(f"monitor_frames: argument 'filter': {exc}") from None


def _check_program_or_text(a: dict) -> None:
    if (a["program"] is None) == (a["text"] is None):
        raise CommandError("check_program: give exactly one of 'program' (a name) or 'text'")


_PROGRAM = Arg(str, max_length=MAX_NAME, doc="program name")
_TEXT = Arg(str, max_length=MAX_PROGRAM_TEXT)
_LINE = Arg(int, low=1, high=1e9, doc="1-based program line")
_COLUMN = Arg(int, None, low=1, high=1e9, nullable=True, doc="1-based column (MOVC, MOVS)")


def _internal(name: str, handler: str, doc: str) -> CommandSpec:
    return CommandSpec(name, False, "kernel", doc, handler=handler, internal=True)


API = (
    CommandSpec("take_control", False, "service", "become the controlling session (force: take it from another)",
                {"force": Arg(bool, False)}, handler="cabinet.take_control"),
    CommandSpec("release_control", False, "service", "stop being the controlling session", {"force": Arg(bool, False)}, handler="cabinet.release_control"),
    CommandSpec("get_state", False, "service", "the latest state snapshot (as the `state` event's data)", handler="cabinet.get_state"),
    CommandSpec("get_statistics", False, "kernel", "cycle counters of the cyclic task: `cycles`, `late_cycles`, "
                "`late_after_work` (of those, the ones whose previous cycle overran), `long_works` (cycles "
                "whose work took over 2 ms: [thread busy, thread held]), `longest_work_ms` ([wall, CPU]), "
                "`gc` (collections and longest pause per generation), `overruns` (skipped "
                "periods), `jitter_histogram` (cumulative start-jitter counts, `bin_ms` wide), "
                "`plant_cpu_seconds` (the emulated drives' CPU in the kernel's thread), `slowest_commands` "
                "(the kernel commands of the longest single runs between two cycles: runs, [wall, CPU] ms)", handler="observation.get_statistics"),
    CommandSpec("get_robot", False, "service", "joints, DH table, base, tool, home and period of the robot; `jog`: "
                "the jog speeds at 100 % (`joint_deg_s` per joint, the TCP's `linear_mm_s` and `angular_deg_s`)", handler="cabinet.get_robot"),
    CommandSpec("list_programs", False, "service", "`data.programs`: names of `*.prg` in the programs folder", handler="programs.list_programs"),
    CommandSpec("read_program", False, "service", "`data.text`, `data.path` of one program", {"program": _PROGRAM}, handler="programs.read_program"),
    CommandSpec("check_program", False, "service", "`data.errors` of a stored program or of a text",
                {"program": Arg(str, None, nullable=True, max_length=MAX_NAME), "text": Arg(str, None, nullable=True,
                                                                                          max_length=MAX_PROGRAM_TEXT)},
                _check_program_or_text, handler="programs.check_program"),
    CommandSpec("monitor_frames", False, "service", "start/stop `frames` events for this session: with each "
                "state event the newest `rows` frames `filter` passed since the last one (candump's `id:mask`, "
                "`id~mask`, hex, comma-separated; empty: all) and the counters `seen`, `passed`, `left_out`; "
                "the same filter again keeps the counters", {
        "on": Arg(bool),
        "filter": Arg(str, "", max_length=MAX_FILTER_TEXT, doc="candump filter"),
        "rows": Arg(int, 50, low=1, high=MAX_ROWS, doc="frames per batch at most (the rows the monitor shows)")},
                _check_frame_filter, handler="cabinet.monitor_frames"),
    CommandSpec("servo_on", True, "kernel", "enable the six drives (CiA 402 enable sequence)", handler="kernel.servo_on"),
    CommandSpec("servo_off", True, "kernel", "disable the drives", handler="kernel.servo_off"),
    CommandSpec("set_mode", True, "kernel", "operating mode; stops motion", {"mode": Arg(str, choices=("T1", "T2", "AUTO"))}, handler="kernel.set_mode"),
    CommandSpec("enabling", True, "kernel", "the three-position enabling switch; `enabled` must be refreshed at "
                "least every 0.25 s", {"state": Arg(str, choices=("released", "enabled", "panic"))}, handler="kernel.set_enabling"),
    CommandSpec("jog", True, "service", "jog one axis (continuous: repeat every 0.05 s while held; incremental: one "
                "step); `tool` / `user_frame`: a named tool (its TCP for world and tool jogs) and frame (the "
                "axes of a world jog) of tools.yaml", {
        "frame": Arg(str, choices=("joint", "world", "tool")),
        "axis": Arg((int, str)),
        "direction": Arg(int),
        "mode": Arg(str, "continuous", choices=("continuous", "incremental")),
        "step": Arg(float, None, low=0.01, high=10.0, nullable=True),
        "speed": Arg(float, 100.0, low=1.0, high=100.0),
        "tool": Arg(str, None, nullable=True, max_length=MAX_NAME, doc="a named tool of tools.yaml"),
        "user_frame": Arg(str, None, nullable=True, max_length=MAX_NAME, doc="a named frame of tools.yaml"),
    }, _check_jog, handler="teach.jog"),
    CommandSpec("jog_stop", True, "kernel", "stop jogging now (jerk-limited)", handler="supervisor.jog_stop"),
    CommandSpec("teach", True, "service", "store the current pose as a point of a program (saved atomically)",
                {"program": _PROGRAM, "point": Arg(str, max_length=MAX_NAME)}, handler="teach.teach"),
    CommandSpec("touch_up", True, "service", "store the current pose into the point of the motion at `line` (for "
                "MOVC/MOVS the one under `column`), in the TOOL and FRAME in effect there; every other byte "
                "stays (saved atomically)", {"program": _PROGRAM, "line": _LINE, "column": _COLUMN}, handler="teach.touch_up"),
    CommandSpec("move_to_point", True, "service", "T1/T2, enabling held: a slow joint move to the point of the "
                "motion at `line` (`column` as for touch_up), executed like an incremental jog",
                {"program": _PROGRAM, "line": _LINE, "column": _COLUMN}, handler="teach.move_to_point"),
    CommandSpec("list_tools", False, "service", "the cell's named tools and frames (tools.yaml): `data.tools`, "
                "`data.frames` as `{name, values}` (mm, deg), `data.errors` of the file", handler="teach.list_tools"),
    CommandSpec("record_touch", False, "service", "the pose to record for a calibration touch: `joints` [deg], "
                "`flange` and `tcp` poses [mm, deg] (the setpoint at rest)", handler="teach.record_touch"),
    CommandSpec("calibrate_tool", True, "service", "TCP from 4 to 16 touches of one fixed point (`touches`: joints "
                "[deg] of record_touch); optional `z`, `x` (TCP and Z, X); `name` saves it in tools.yaml; "
                "`data` has `tool`, `errors_mm`, `mean_error_mm`, `max_error_mm`, `warning`",
                {"touches": Arg(list), "z": Arg(list, None, nullable=True), "x": Arg(list, None, nullable=True),
              "save_as": Arg(str, None, nullable=True, max_length=MAX_NAME)}, handler="teach.calibrate_tool"),
    CommandSpec("calibrate_frame", True, "service", "user frame from three touches (joints [deg]): origin, a point "
                "on +X, a point in the XY plane (+Y side), touched with `tool` (a tools.yaml name, null: the "
                "robot's tool); `save_as` (a name) saves it in tools.yaml", {
                 "origin": Arg(list), "on_x": Arg(list), "in_xy": Arg(list),
                 "tool": Arg(str, None, nullable=True, max_length=MAX_NAME),
                 "save_as": Arg(str, None, nullable=True, max_length=MAX_NAME)}, handler="teach.calibrate_frame"),
    CommandSpec("save_program", True, "service", "atomic save; `data.errors` lists checker errors",
                {"program": _PROGRAM, "text": _TEXT}, handler="programs.save_program"),
    CommandSpec("load_program", True, "service", "select the program to run (must check clean); `data` has its "
                "text, listing and points", {"program": _PROGRAM}, handler="programs.load_program"),
    CommandSpec("run", True, "service", "run the loaded program (from a line: approach first)",
                {"from_line": Arg(int, None, low=1, high=1e9, nullable=True)}, handler="runs.run"),
    CommandSpec("step", True, "service", "execute one instruction and hold at its end", handler="runs.step"),
    CommandSpec("step_back", True, "kernel", "T1/T2, a held program: step back one instruction on the path just "
                "executed, at reduced speed (`step`/`continue` go forward again); `data.line` is where it stops", handler="supervisor.step_back"),
    CommandSpec("hold", True, "kernel", "jerk-limited stop on the path", handler="supervisor.hold"),
    CommandSpec("continue", True, "service", "resume on the same path (returns to it first after a stop off it)", handler="runs.continue_run"),
    CommandSpec("stop", True, "kernel", "abort the program with a controlled stop", handler="supervisor.stop_program"),
    CommandSpec("set_override", True, "kernel", "speed override, applied smoothly", {"percent": Arg(float, low=1.0, high=100.0)}, handler="kernel.set_override"),
    CommandSpec("estop", True, "kernel", "E-stop button: pressed = quick stop on every drive", {"pressed": Arg(bool)}, handler="kernel.estop"),
    CommandSpec("reset", True, "kernel", "clear E-stop (once released) and faults; acknowledges alarms", handler="kernel.reset"),
    CommandSpec("ack_alarm", True, "kernel", "acknowledge one alarm", {"id": Arg(int, low=0, high=2**31)}, handler="kernel.ack_alarm"),
    CommandSpec("set_input", True, "kernel", "simulated sensor", {"index": Arg(int, low=1, high=16), "value": Arg(bool)}, handler="kernel.set_input"),
    CommandSpec("set_load", True, "kernel", "the payload on the flange the dynamics assume until a program's LOAD (kg, mm in the flange frame)",
                {"mass": Arg(float, low=0.0, high=100.0), "cx": Arg(float, 0.0, low=-2000.0, high=2000.0),
              "cy": Arg(float, 0.0, low=-2000.0, high=2000.0), "cz": Arg(float, 0.0, low=-2000.0, high=2000.0)}, handler="kernel.set_load"),
    CommandSpec("inject_fault", True, "kernel", "test and training aid (simulated drives only); a `collision` "
                "acts at the active tool's tip from the next cycle (dynamics plant): `force` [N], `direction` "
                "[x, y, z] in world axes (null: against the TCP's motion, down when it stands)", {
        "axis": Arg(int, low=1, high=6), "kind": Arg(str, choices=FAULT_KINDS),
        "force": Arg(float, 50.0, low=0.0, high=2000.0), "direction": Arg(list, None, nullable=True)},
                handler="kernel.inject_fault"),
    CommandSpec("set_collision_sensitivity", True, "kernel", "collision supervision's sensitivity [%]: one number "
                "for every axis or six (100 the default, lower more sensitive, 0 off; a program's SUPERVISION "
                "overrides it in its section); `data` as collision_sensitivity", {"percent": Arg((float, list))},
                handler="collision.set_collision_sensitivity"),
    CommandSpec("set_collision_retract", True, "kernel", "the reaction after a collision stop (opt-in, off by "
                "default): `on`, the arm goes `distance_mm` back along its path at reduced speed, then the "
                "drives go off with the alarm kept (a program's SUPERVISION ... RETRACT= overrides it in its "
                "section); `data` as collision_sensitivity",
                {"on": Arg(bool), "distance_mm": Arg(float, 5.0, low=0.1, high=50.0, doc="back along the path [mm]")},
                handler="collision.set_collision_retract"),
    CommandSpec("collision_sensitivity", False, "kernel", "`data`: `supervised`, `cabinet`, `section` (a "
                "program's SUPERVISION or null), `in_force` [%], `thresholds_nm` (each axis's static "
                "threshold), `limits_nm` (its whole threshold in the last cycle), `tool` (the active flange2tcp), "
                "`retract_mm` (`cabinet`, `section`, `in_force`: 0 off; `last`: how far the last retract went)",
                handler="collision.collision_sensitivity"),
    CommandSpec("collision_map", False, "service", "the sensitivity map now: the smallest force [N] at the "
                "active tool's TCP collision supervision detects along each world direction (`directions_n`), "
                "the weakest direction (`weakest`, `weakest_n`; null: blind) and `strongest_n`",
                handler="loads.collision_map"),
    CommandSpec("identify_load", True, "service", "load identification: move to the safe pose and swing axes 3, 5 "
                "and 6 (as an incremental jog: T2, the enabling switch held; jog_stop stops it) while the "
                "drives' torques are recorded; `data`: `seconds`, `pose` [deg], `axes`",
                {"duration": Arg(float, 6.0, low=2.0, high=60.0, doc="the excitation [s]")},
                handler="loads.identify_load"),
    CommandSpec("load_identification", True, "service", "once identify_load's motion has ended: the fit (`mass` "
                "[kg], `cog_mm`, `inertia` [kg m^2] or null, each with its `*_std`, `residual_rms_nm`, `load`: "
                "the LOAD(...) line); `apply`: make it the active load (as set_load)",
                {"apply": Arg(bool, False)}, handler="loads.load_identification"),
)

# --- internal: what the service side asks of the kernel (never from a client; not validated) ----
INTERNAL = (
    _internal("jog_continuous", "supervisor.jog_continuous", "start or refresh a continuous jog (tool, axes resolved)"),
    _internal("jog_prepare", "supervisor.jog_prepare", "may an incremental jog start, and from where"),
    _internal("jog_path", "supervisor.jog_path", "start a planned incremental jog"),
    _internal("teach_pose", "kernel.teach_pose", "the joints to store when teaching"),
    _internal("control_changed", "kernel.control_changed", "who holds control; why it was lost"),
    _internal("service_warning", "observation.service_warning", "a service-side finding as a warning alarm (stored drive parameters)"),
    _internal("frame_tap", "observation.frame_tap", "collect the bus's frames for `frames` events"),
    _internal("watched", "observation.watched", "whether any session listens to state events"),
    _internal("refresh_state", "observation.refresh_state", "nothing: the reply's raw state is the present one"),
    _internal("loaded_modules", "observation.loaded_modules", "the controller modules in the kernel's process"),
    _internal("recording", "observation.recording", "start/stop the recorder, or what it kept"),
    _internal("end_jog_section", "collision.end_jog_section", "load identification's raised supervision ends"),
    _internal("set_program", "supervisor.set_program", "the program selected to run"),
    _internal("forget_cycles", "supervisor.forget_cycles", "a changed program's cycle times are void"),
    _internal("may_save", "supervisor.may_save", "may this program be saved now"),
    _internal("run_prepare", "supervisor.run_prepare", "may a run start or go on, and from where"),
    _internal("run_start", "supervisor.run_start", "start a run (its steps follow)"),
    _internal("run_steps", "supervisor.run_steps", "the next planned steps of a run"),
    _internal("run_error", "supervisor.run_error", "the run ends with the interpreter's or planner's error"),
    _internal("run_resume", "supervisor.run_resume", "continue or step a held run"),
)

#: Every command, API and internal, by name: the one table
TABLE: dict[str, CommandSpec] = {spec.name: spec for spec in (*API, *INTERNAL)}
#: The API's commands (what a client may send), by name
COMMANDS: dict[str, CommandSpec] = {spec.name: spec for spec in API}


def handlers(side: str, owners: dict[str, object]) -> dict[str, Callable]:
    """The bound handler of every command of ``side`` ("kernel" or "service"), from ``owners``
    (owner name -> the object whose method it is); a command without its method is an error
    at start-up, not at its first use."""
    out = {}
    for spec in TABLE.values():
        if spec.side == side:
            owner, method = spec.handler.split(".")
            out[spec.name] = getattr(owners[owner], method)
    return out


def validate(cmd: Any, args: Any) -> tuple[CommandSpec, dict]:
    """Check a command against :data:`COMMANDS`; returns its spec and the arguments with defaults."""
    if not isinstance(cmd, str) or not cmd:
        raise CommandError(f"'cmd' must be a command name (a string), got {type(cmd).__name__}")
    spec = COMMANDS.get(cmd)
    if spec is None:
        known = ", ".join(sorted(COMMANDS))
        shown = cmd if len(cmd) <= 40 else cmd[:40] + "..."
        raise CommandError(f"unknown command {shown!r}; known commands: {known}")
    if args is None:
        args = {}
    if not isinstance(args, dict):
        raise CommandError(f"{cmd}: 'args' must be an object, got {type(args).__name__}")
    unknown = sorted(set(args) - set(spec.args))
    if unknown:
        expected = ", ".join(spec.args) or "none"
        names = ", ".join(repr(u if len(str(u)) <= 40 else str(u)[:40] + "...") for u in unknown[:5])
        raise CommandError(f"{cmd}: unknown argument(s) {names} (expected: {expected})")
    out = {}
    for name, arg in spec.args.items():
        if name in args:
            out[name] = arg.check(cmd, name, args[name])
        elif arg.default is _MISSING:
            raise CommandError(f"{cmd}: missing argument '{name}'")
        else:
            out[name] = arg.default
    if spec.check is not None:
        spec.check(out)
    return spec, out


def markdown_table() -> str:
    """The command table of docs/api.md, generated from :data:`COMMANDS`."""
    rows = ["| command | control | runs in | args | meaning |", "|---|---|---|---|---|"]
    for spec in COMMANDS.values():
        args = ", ".join(f"`{n}: {a.describe()}`" for n, a in spec.args.items()) or ""
        rows.append(f"| `{spec.name}` | {'yes' if spec.needs_control else 'no'} | {spec.side} | {args} | {spec.doc} |")
    return "\n".join(rows)

