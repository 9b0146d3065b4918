"""The variant axes of a batch: robot, payload, override, plant, each a list of values.

A batch is the cross product of its programs and one value of every axis. An axis is generic:
it parses its command-line values (``--override 50,100``), names a value in a job's name
(``override=50``) and puts it into the :class:`RunSettings` of a job, the options a single
lockstep run takes (the cabinet's robot and drive options, the run's override, the active load
set through the API before the run). A new axis is one more :class:`Axis` in :data:`AXES`.

Values are checked here, at the edge, with the rule in the message: an override is 1 to 100 %
(as ``controller run --override``), a payload ``MASS[:CX:CY:CZ]`` in kg and mm (as the
language's ``LOAD(mass, cx, cy, cz)``), a plant one of the emulated drives' plants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

from controller.errors import ControllerError
from controller.robot.dynamics import MAX_PAYLOAD_MASS, MAX_PAYLOAD_OFFSET   # kg, m: LOAD's limits

#: Most values one axis takes (a cross product beyond this is a typing mistake).
MAX_VALUES = 64
#: Longest text of one axis option.
MAX_TEXT = 4096


@dataclass
class RunSettings:
    """Everything one lockstep run is given besides its program files (SI where a unit applies).

    ``load`` is ``(mass kg, cx, cy, cz mm)`` or None (an empty flange); ``plant`` None keeps
    the cabinet's default drives.
    """

    robot: str = "sr4c"
    override: float = 100.0
    load: tuple[float, float, float, float] | None = None
    plant: str | None = None
    timeout: float = 3600.0
    period: float = 0.004
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"robot": self.robot, "override": self.override,
                "load": list(self.load) if self.load is not None else None, "plant": self.plant,
                "timeout": self.timeout, "period": self.period, "extra": dict(self.extra)}


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ControllerError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise ControllerError(f"{what}: {text!r} is not a finite number")
    return value


def parse_override(text: str) -> float:
    value = _number(text.strip().rstrip("%"), "--override")
    if not 1.0 <= value <= 100.0:
        raise ControllerError(f"--override {text}: use 1 to 100 (%)")
    return value


def parse_payload(text: str) -> tuple[float, float, float, float] | None:
    """``MASS`` or ``MASS:CX:CY:CZ`` (kg, mm in the flange frame); ``0`` or ``none``: no load."""
    text = text.strip()
    if text.lower() in ("none", "0"):
        return None
    parts = text.split(":")
    parts[0] = parts[0].strip().removesuffix("kg")
    if len(parts) not in (1, 4):
        raise ControllerError(f"--payload {text}: give MASS or MASS:CX:CY:CZ (kg, then mm on the "
                              "flange), as in 4 or 4:0:0:60")
    mass, *cog = [_number(p, f"--payload {text}") for p in parts]
    cog = cog or [0.0, 0.0, 0.0]
    if not 0.0 <= mass <= MAX_PAYLOAD_MASS:
        raise ControllerError(f"--payload {text}: the mass is 0 to {MAX_PAYLOAD_MASS:g} kg")
    if math.hypot(*cog) > MAX_PAYLOAD_OFFSET * 1e3:
        raise ControllerError(f"--payload {text}: the centre of gravity is within "
                              f"{MAX_PAYLOAD_OFFSET * 1e3:g} mm of the flange")
    return (mass, *cog)


def parse_plant(text: str) -> str:
    from controller.batch.adapter import plants

    name = text.strip().lower()
    if name not in plants():
        raise ControllerError(f"--plant {text}: give one of {', '.join(plants())}")
    return name


def parse_robot(text: str) -> str:
    text = text.strip()
    if not text:
        raise ControllerError("--robot: give a robot name (sr4c) or a robot file")
    return text


def _payload_label(load) -> str:
    if load is None:
        return "0kg"
    mass, *cog = load
    return f"{mass:g}kg" + ("" if not any(cog) else "@" + ":".join(f"{c:g}" for c in cog))


@dataclass(frozen=True)
class Axis:
    """One variant axis: its option name, parser of one value, label and effect on a run."""

    name: str
    parse: Callable[[str], Any]
    label: Callable[[Any], str]
    apply: Callable[[RunSettings, Any], None]


AXES: tuple[Axis, ...] = (
    Axis("robot", parse_robot, str, lambda s, v: setattr(s, "robot", v)),
    Axis("payload", parse_payload, _payload_label, lambda s, v: setattr(s, "load", v)),
    Axis("override", parse_override, lambda v: f"{v:g}", lambda s, v: setattr(s, "override", v)),
    Axis("plant", parse_plant, str, lambda s, v: setattr(s, "plant", v)),
)
AXIS = {a.name: a for a in AXES}


def parse_axis(name: str, text: str | None) -> list:
    """The values of axis ``name`` from ``A,B,C`` (duplicates dropped, order kept); None: []."""
    if text is None:
        return []
    if len(text) > MAX_TEXT:
        raise ControllerError(f"--{name}: at most {MAX_TEXT} characters")
    items = [t for t in text.split(",") if t.strip()]
    if not items:
        raise ControllerError(f"--{name}: give at least one value")
    if len(items) > MAX_VALUES:
        raise ControllerError(f"--{name}: at most {MAX_VALUES} values, got {len(items)}")
    values = []
    for item in items:
        value = AXIS[name].parse(item)
        if value not in values:
            values.append(value)
    return values


def variant_label(variant: dict[str, Any]) -> str:
    """``override=50,payload=4kg`` (axes in :data:`AXES` order; an empty variant: '')."""
    return ",".join(f"{a.name}={a.label(variant[a.name])}" for a in AXES if a.name in variant)


def settings_of(variant: dict[str, Any], base: RunSettings) -> RunSettings:
    """``base`` with every axis value of ``variant`` applied."""
    settings = RunSettings(**{**base.__dict__, "extra": dict(base.extra)})
    for a in AXES:
        if a.name in variant:
            a.apply(settings, variant[a.name])
    return settings
