"""The command registry: every API command declared once, with its arguments and its side.

A :class:`CommandSpec` says a command's name, whether it needs control, its argument schema, a
cross-argument check, where it runs (``"kernel"``: in the motion kernel, between two cycles;
``"service"``: in the cabinet's service side, where files, the checker, the interpreter and the
planner live) and a one-line description. Validation (:func:`validate`), the command table of
docs/api.md (:func:`markdown_table`) and the client's methods come from :data:`COMMANDS`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

from controller.errors import CommandError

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
    """One command of the API."""

    name: str
    needs_control: bool
    side: str                                  # "kernel" or "service"
    doc: str
    args: dict[str, Arg] = field(default_factory=dict)
    check: Callable[[dict], None] | None = None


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


def _check_program_or_text(a: dict) -> None:
    if (a["program"] is None) == (a["text"] is None):
        raise CommandError("check_program: give exactly one of 'program' (a name) or 'text'")


_PROGRAM = Arg(str, max_length=MAX_NAME, doc="program name")
_TEXT = Arg(str, max_length=MAX_PROGRAM_TEXT)
_LINE = Arg(int, low=1, high=1e9, doc="1-based program line")
_COLUMN = Arg(int, None, low=1, high=1e9, nullable=True, doc="1-based column (MOVC, MOVS)")

COMMANDS: dict[str, CommandSpec] = {}


def _declare(name: str, needs_control: bool, side: str, doc: str, args: dict | None = None,
             check: Callable[[dict], None] | None = None) -> None:
    COMMANDS[name] = CommandSpec(name, needs_control, side, doc, args or {}, check)


_declare("take_control", False, "service", "become the controlling session (force: take it from another)",
         {"force": Arg(bool, False)})
_declare("release_control", False, "service", "stop being the controlling session", {"force": Arg(bool, False)})
_declare("get_state", False, "service", "the latest state snapshot (as the `state` event's data)")
_declare("get_statistics", False, "kernel", "cycle counters of the cyclic task: `cycles`, `late_cycles`, "
         "`late_after_work` (of those, the ones whose previous cycle overran), `long_works` (cycles "
         "whose work took over 2 ms: [thread busy, thread held]), `longest_work_ms` ([wall, CPU]), "
         "`gc` (collections and longest pause per generation), `overruns` (skipped "
         "periods), `jitter_histogram` (cumulative start-jitter counts, `bin_ms` wide), "
         "`plant_cpu_seconds` (the emulated drives' CPU in the kernel's thread), `slowest_commands` "
         "(the kernel commands of the longest single runs between two cycles: runs, [wall, CPU] ms)")
_declare("get_robot", False, "service", "joints, DH table, base, tool, home and period of the robot")
_declare("list_programs", False, "service", "`data.programs`: names of `*.prg` in the programs folder")
_declare("read_program", False, "service", "`data.text`, `data.path` of one program", {"program": _PROGRAM})
_declare("check_program", False, "service", "`data.errors` of a stored program or of a text",
         {"program": Arg(str, None, nullable=True, max_length=MAX_NAME), "text": Arg(str, None, nullable=True,
                                                                                      max_length=MAX_PROGRAM_TEXT)},
         _check_program_or_text)
_declare("monitor_frames", False, "service", "start/stop `frames` events for this session", {"on": Arg(bool)})
_declare("servo_on", True, "kernel", "enable the six drives (CiA 402 enable sequence)")
_declare("servo_off", True, "kernel", "disable the drives")
_declare("set_mode", True, "kernel", "operating mode; stops motion", {"mode": Arg(str, choices=("T1", "T2", "AUTO"))})
_declare("enabling", True, "kernel", "the three-position enabling switch; `enabled` must be refreshed at "
         "least every 0.25 s", {"state": Arg(str, choices=("released", "enabled", "panic"))})
_declare("jog", True, "service", "jog one axis (continuous: repeat every 0.05 s while held; incremental: one "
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
}, _check_jog)
_declare("jog_stop", True, "kernel", "stop jogging now (jerk-limited)")
_declare("teach", True, "service", "store the current pose as a point of a program (saved atomically)",
         {"program": _PROGRAM, "point": Arg(str, max_length=MAX_NAME)})
_declare("touch_up", True, "service", "store the current pose into the point of the motion at `line` (for "
         "MOVC/MOVS the one under `column`), in the TOOL and FRAME in effect there; every other byte "
         "stays (saved atomically)", {"program": _PROGRAM, "line": _LINE, "column": _COLUMN})
_declare("move_to_point", True, "service", "T1/T2, enabling held: a slow joint move to the point of the "
         "motion at `line` (`column` as for touch_up), executed like an incremental jog",
         {"program": _PROGRAM, "line": _LINE, "column": _COLUMN})
_declare("list_tools", False, "service", "the cell's named tools and frames (tools.yaml): `data.tools`, "
         "`data.frames` as `{name, values}` (mm, deg), `data.errors` of the file")
_declare("record_touch", False, "service", "the pose to record for a calibration touch: `joints` [deg], "
         "`flange` and `tcp` poses [mm, deg] (the setpoint at rest)")
_declare("calibrate_tool", True, "service", "TCP from 4 to 16 touches of one fixed point (`touches`: joints "
         "[deg] of record_touch); optional `z`, `x` (TCP and Z, X); `name` saves it in tools.yaml; "
         "`data` has `tool`, `errors_mm`, `mean_error_mm`, `max_error_mm`, `warning`",
         {"touches": Arg(list), "z": Arg(list, None, nullable=True), "x": Arg(list, None, nullable=True),
          "save_as": Arg(str, None, nullable=True, max_length=MAX_NAME)})
_declare("calibrate_frame", True, "service", "user frame from three touches (joints [deg]): origin, a point "
         "on +X, a point in the XY plane (+Y side), touched with `tool` (a tools.yaml name, null: the "
         "robot's tool); `save_as` (a name) saves it in tools.yaml", {
             "origin": Arg(list), "on_x": Arg(list), "in_xy": Arg(list),
             "tool": Arg(str, None, nullable=True, max_length=MAX_NAME),
             "save_as": Arg(str, None, nullable=True, max_length=MAX_NAME)})
_declare("save_program", True, "service", "atomic save; `data.errors` lists checker errors",
         {"program": _PROGRAM, "text": _TEXT})
_declare("load_program", True, "service", "select the program to run (must check clean); `data` has its "
         "text, listing and points", {"program": _PROGRAM})
_declare("run", True, "service", "run the loaded program (from a line: approach first)",
         {"from_line": Arg(int, None, low=1, high=1e9, nullable=True)})
_declare("step", True, "service", "execute one instruction and hold at its end")
_declare("step_back", True, "kernel", "T1/T2, a held program: step back one instruction on the path just "
         "executed, at reduced speed (`step`/`continue` go forward again); `data.line` is where it stops")
_declare("hold", True, "kernel", "jerk-limited stop on the path")
_declare("continue", True, "service", "resume on the same path (returns to it first after a stop off it)")
_declare("stop", True, "kernel", "abort the program with a controlled stop")
_declare("set_override", True, "kernel", "speed override, applied smoothly", {"percent": Arg(float, low=1.0, high=100.0)})
_declare("estop", True, "kernel", "E-stop button: pressed = quick stop on every drive", {"pressed": Arg(bool)})
_declare("reset", True, "kernel", "clear E-stop (once released) and faults; acknowledges alarms")
_declare("ack_alarm", True, "kernel", "acknowledge one alarm", {"id": Arg(int, low=0, high=2**31)})
_declare("set_input", True, "kernel", "simulated sensor", {"index": Arg(int, low=1, high=16), "value": Arg(bool)})
_declare("set_load", True, "kernel", "the payload on the flange the dynamics assume until a program's LOAD (kg, mm in the flange frame)",
         {"mass": Arg(float, low=0.0, high=100.0), "cx": Arg(float, 0.0, low=-2000.0, high=2000.0),
          "cy": Arg(float, 0.0, low=-2000.0, high=2000.0), "cz": Arg(float, 0.0, low=-2000.0, high=2000.0)})
_declare("inject_fault", True, "kernel", "test and training aid (simulated drives only); a `collision` "
         "acts at the active tool's tip from the next cycle (dynamics plant): `force` [N], `direction` "
         "[x, y, z] in world axes (null: against the TCP's motion, down when it stands)", {
    "axis": Arg(int, low=1, high=6), "kind": Arg(str, choices=FAULT_KINDS),
    "force": Arg(float, 50.0, low=0.0, high=2000.0), "direction": Arg(list, None, nullable=True)})
_declare("set_collision_sensitivity", True, "kernel", "collision supervision's sensitivity [%]: one number "
         "for every axis or six (100 the default, lower more sensitive, 0 off; a program's SUPERVISION "
         "overrides it in its section); `data` as collision_sensitivity", {"percent": Arg((float, list))})
_declare("collision_sensitivity", False, "kernel", "`data`: `supervised`, `cabinet`, `section` (a "
         "program's SUPERVISION or null), `in_force` [%], `thresholds_nm` (each axis's static "
         "threshold), `limits_nm` (its whole threshold in the last cycle), `tool` (the active flange2tcp)")
_declare("identify_load", True, "service", "load identification: move to the safe pose and swing axes 3, 5 "
         "and 6 (as an incremental jog: the mode's rules and the enabling switch apply; jog_stop stops it) "
         "while the drives' torques are recorded; `data`: `seconds`, `pose` [deg], `axes`",
         {"duration": Arg(float, 6.0, low=2.0, high=60.0, doc="the excitation [s]")})
_declare("load_identification", True, "service", "once identify_load's motion has ended: the fit (`mass` "
         "[kg], `cog_mm`, `inertia` [kg m^2] or null, each with its `*_std`, `residual_rms_nm`, `load`: "
         "the LOAD(...) line); `apply`: make it the active load (as set_load)",
         {"apply": Arg(bool, False)})
_declare("collision_map", False, "service", "the sensitivity map now: the smallest force [N] at the "
         "active tool's TCP collision supervision detects along each world direction (`directions_n`), "
         "the weakest direction (`weakest`, `weakest_n`; null: blind) and `strongest_n`")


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

