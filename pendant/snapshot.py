"""A typed, read-only view of the controller's ``state`` event (docs/api.md).

The pendant shows what the controller reports and nothing else; this module turns the event's
JSON-like dict into one immutable object so that widgets never index raw dicts or guess at
missing keys. Units are those of the API edge: mm, deg, mm/s, deg/s, % (nothing is converted).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

AXES = 6
IO_CHANNELS = 16
CARTESIAN_NAMES = ("X", "Y", "Z", "RX", "RY", "RZ")
CARTESIAN_AXES = ("x", "y", "z", "rx", "ry", "rz")


def _floats(values: Any, n: int) -> tuple[float, ...]:
    try:
        out = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        return (0.0,) * n
    return out if len(out) == n else (out + (0.0,) * n)[:n]


def _bools(values: Any, n: int) -> tuple[bool, ...]:
    try:
        out = tuple(bool(v) for v in values)
    except TypeError:
        return (False,) * n
    return (out + (False,) * n)[:n]


@dataclass(frozen=True)
class Alarm:
    """One alarm as the controller lists it."""

    id: int
    code: str
    text: str
    axis: int | None
    time: float
    active: bool
    acknowledged: bool

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Alarm":
        axis = d.get("axis")
        return cls(
            id=int(d.get("id", 0)),
            code=str(d.get("code", "")),
            text=str(d.get("text", "")),
            axis=int(axis) if axis is not None else None,
            time=float(d.get("time", 0.0) or 0.0),
            active=bool(d.get("active", False)),
            acknowledged=bool(d.get("acknowledged", False)),
        )


#: The holding-brake states a drive row may report (docs/api.md); anything else shows as unknown.
BRAKE_STATES = ("closed", "releasing", "open", "fault")


@dataclass(frozen=True)
class Drive:
    """One drive's CiA 402 view: ``torque`` in % of the motor's rated torque, ``brake`` one of
    :data:`BRAKE_STATES` or ``"?"`` (a controller that does not report it)."""

    axis: int
    state: str
    statusword: int
    following_error: float
    torque: float
    brake: str = "?"

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Drive":
        brake = d.get("brake")
        return cls(
            axis=int(d.get("axis", 0)),
            state=str(d.get("state", "?")),
            statusword=int(d.get("statusword", 0) or 0),
            following_error=float(d.get("following_error", 0.0) or 0.0),
            torque=float(d.get("torque", 0.0) or 0.0),
            brake=brake if brake in BRAKE_STATES else "?",
        )


@dataclass(frozen=True)
class Payload:
    """The load the controller's dynamics assume: mass [kg], centre of gravity [mm, flange frame]."""

    mass: float
    cog: tuple[float, float, float]

    @classmethod
    def from_dict(cls, d: Any) -> "Payload | None":
        """None for no payload (null, a zero mass or something that is not one)."""
        if not isinstance(d, Mapping):
            return None
        try:
            mass = float(d.get("mass", 0.0) or 0.0)
        except (TypeError, ValueError):
            return None
        if not 0.0 < mass < math.inf:
            return None
        x, y, z = _floats(d.get("cog", ()), 3)
        return cls(mass=mass, cog=(x, y, z))


@dataclass(frozen=True)
class BusHealth:
    load: float = 0.0
    frames_per_s: float = 0.0
    late_cycles: int = 0
    cycles: int = 0
    jitter_p99_ms: float = 0.0

    @property
    def late_share(self) -> float:
        """Share of late cycles, 0..1."""
        return self.late_cycles / self.cycles if self.cycles else 0.0

    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None) -> "BusHealth":
        d = d or {}
        return cls(
            load=float(d.get("load", 0.0) or 0.0),
            frames_per_s=float(d.get("frames_per_s", 0.0) or 0.0),
            late_cycles=int(d.get("late_cycles", 0) or 0),
            cycles=int(d.get("cycles", 0) or 0),
            jitter_p99_ms=float(d.get("jitter_p99_ms", 0.0) or 0.0),
        )


def _text(value: Any, limit: int = 200) -> str | None:
    """A short text from the controller, or None."""
    return str(value)[:limit] if value else None


@dataclass(frozen=True)
class Snapshot:
    """The controller's latest state, as shown on every screen."""

    connected: bool = False
    time: float = 0.0
    state: str = "booting"
    mode: str = "T1"
    override: float = 100.0
    servo: bool = False
    enabling: str = "released"
    estop: bool = False
    program: str | None = None
    line: int | None = None
    program_state: str = "none"
    joints: tuple[float, ...] = (0.0,) * AXES
    joint_velocities: tuple[float, ...] = (0.0,) * AXES
    pose: tuple[float, ...] = (0.0,) * AXES
    tcp_speed: float = 0.0
    inputs: tuple[bool, ...] = (False,) * IO_CHANNELS
    outputs: tuple[bool, ...] = (False,) * IO_CHANNELS
    driven_inputs: tuple[int, ...] = ()  # 1-based inputs the controller's cell file drives
    alarms: tuple[Alarm, ...] = ()
    drives: tuple[Drive, ...] = ()
    payload: Payload | None = None  # the active load (set_load or a program's LOAD), None: none
    bus: BusHealth = field(default_factory=BusHealth)
    waiting_for: str | None = None  # the condition of a WAIT DI being waited on
    message: str | None = None  # why the last jog or program stopped by itself
    control: int | None = None  # id of the session holding control
    cycle_time: Mapping[str, Any] = field(default_factory=dict)  # last/best/per_line (docs/api.md)
    enabling_reason: str | None = None  # why the switch is not held: operator, watchdog, control lost
    hold_reason: str | None = None  # why motion last stopped (hold, a watchdog, a fault...)
    boot: str | None = None  # changes with every start of the controller's kernel

    @property
    def words(self) -> tuple:
        """What the operator must see at once when it changes (the safety state, the mode,
        the program's state and line, alarms, I/O); the rest are figures, shown at a pace."""
        return (self.connected, self.state, self.mode, self.servo, self.enabling, self.estop, self.program, self.line,
                self.program_state, tuple((a.id, a.active, a.acknowledged) for a in self.alarms), self.waiting_for,
                self.message, self.control, self.enabling_reason, self.hold_reason, self.boot, self.inputs, self.outputs,
                tuple((d.state, d.brake) for d in self.drives), round(self.override))

    @property
    def active_alarms(self) -> tuple[Alarm, ...]:
        return tuple(a for a in self.alarms if a.active or not a.acknowledged)

    @classmethod
    def from_event(cls, d: Mapping[str, Any]) -> "Snapshot":
        """Build from a ``state`` event's data (or ``get_state``'s reply data)."""
        line = d.get("line")
        return cls(
            connected=True,
            time=float(d.get("time", 0.0) or 0.0),
            state=str(d.get("state", "booting")),
            mode=str(d.get("mode", "T1")),
            override=float(d.get("override", 100) or 0),
            servo=bool(d.get("servo", False)),
            enabling=str(d.get("enabling", "released")),
            estop=bool(d.get("estop", False)),
            program=d.get("program") or None,
            line=int(line) if line else None,  # 0 or null: no line
            program_state=str(d.get("program_state") or "none"),
            joints=_floats(d.get("joints", ()), AXES),
            joint_velocities=_floats(d.get("joint_velocities", ()), AXES),
            pose=_floats(d.get("pose", ()), AXES),
            tcp_speed=float(d.get("tcp_speed", 0.0) or 0.0),
            inputs=_bools(d.get("inputs", ()), IO_CHANNELS),
            outputs=_bools(d.get("outputs", ()), IO_CHANNELS),
            driven_inputs=tuple(int(i) for i in d.get("driven_inputs", ()) or () if isinstance(i, int) and 1 <= i <= IO_CHANNELS),
            alarms=tuple(Alarm.from_dict(a) for a in d.get("alarms", ()) or ()),
            drives=tuple(Drive.from_dict(x) for x in d.get("drives", ()) or ()),
            payload=Payload.from_dict(d.get("payload")),
            bus=BusHealth.from_dict(d.get("bus")),
            waiting_for=d.get("waiting_for") or None,
            message=d.get("message") or None,
            control=d.get("control"),
            cycle_time=dict(d.get("cycle_time") or {}),
            enabling_reason=_text(d.get("enabling_reason")),
            hold_reason=_text(d.get("hold_reason")),
            boot=_text(d.get("boot")),
        )


@dataclass(frozen=True)
class JointInfo:
    name: str
    min: float
    max: float
    max_velocity: float = 0.0  # deg/s (0: not reported)


@dataclass(frozen=True)
class JogSpeeds:
    """The controller's jog speeds at 100 % (``get_robot``'s ``jog``): deg/s of each joint
    jogged alone, mm/s and deg/s of the TCP in world and tool jogs."""

    joints: tuple[float, ...]
    linear: float
    angular: float

    @classmethod
    def from_reply(cls, d: Any) -> "JogSpeeds | None":
        """None when the reply has none (an older controller) or a figure is not a finite
        non-negative number."""
        if not isinstance(d, Mapping):
            return None
        try:
            joints = tuple(float(v) for v in d.get("joint_deg_s", ())[:AXES])
            linear, angular = float(d.get("linear_mm_s")), float(d.get("angular_deg_s"))
        except (TypeError, ValueError):
            return None
        figures = (*joints, linear, angular)
        if not all(math.isfinite(v) and v >= 0 for v in figures):
            return None
        return cls(joints, linear, angular)


@dataclass(frozen=True)
class RobotInfo:
    """What ``get_robot`` reports: joint names and limits (deg), DH rows (mm, deg)."""

    name: str
    joints: tuple[JointInfo, ...]
    dh: tuple[tuple[float, float, float, float], ...]  # (a mm, alpha deg, d mm, offset deg)
    base: tuple[float, ...] = (0.0,) * 6
    tool: tuple[float, ...] = (0.0,) * 6
    jog: JogSpeeds | None = None   # the jog speeds at 100 %, as the controller reports them

    @classmethod
    def from_reply(cls, d: Mapping[str, Any]) -> "RobotInfo":
        joints = tuple(
            JointInfo(str(j.get("name", f"J{i + 1}")), float(j.get("min", -180)), float(j.get("max", 180)),
                      float(j.get("max_velocity", 0.0) or 0.0))
            for i, j in enumerate(d.get("joints", ()))
        )
        dh = tuple(
            (float(r.get("a", 0)), float(r.get("alpha", 0)), float(r.get("d", 0)), float(r.get("offset", 0)))
            for r in d.get("dh", ())
        )
        return cls(
            name=str(d.get("name", "robot")),
            joints=joints,
            dh=dh,
            base=_floats(d.get("base", (0,) * 6), 6),
            tool=_floats(d.get("tool", (0,) * 6), 6),
            jog=JogSpeeds.from_reply(d.get("jog")),
        )
