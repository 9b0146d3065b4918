"""The home and limit switches of each joint, read from the robot file, as 0x60FD would see them.

The robot file may give each joint a ``switches`` block (degrees, joint side; all keys
optional)::

    switches: {home: 0, home_active: above, negative_limit: -178, positive_limit: 178}

``home`` is a cam switch that is active on one side of its edge (``home_active: above``, the
default, makes it a "positive home switch" in CiA 402 terms, active for positions >= home;
``below`` a negative one). The limit switches are active at and beyond their positions. The
emulated drive reports them in 0x60FD (digital inputs: bit 0 negative limit, bit 1 positive
limit, bit 2 home switch) and uses them for homing (0x6098 methods 1-6, 17-22).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from controller.errors import RobotFileError
from controller.files_safe import load_yaml

DI_NEGATIVE_LIMIT = 1 << 0
DI_POSITIVE_LIMIT = 1 << 1
DI_HOME = 1 << 2
_KEYS = ("home", "home_active", "negative_limit", "positive_limit")


@dataclass(frozen=True)
class Switches:
    """One joint's switches [rad]; None where the joint has none."""

    home: float | None = None
    home_above: bool = True
    negative_limit: float | None = None
    positive_limit: float | None = None

    def inputs(self, q: float) -> int:
        """0x60FD bits at joint position ``q`` [rad]."""
        bits = 0
        if self.negative_limit is not None and q <= self.negative_limit:
            bits |= DI_NEGATIVE_LIMIT
        if self.positive_limit is not None and q >= self.positive_limit:
            bits |= DI_POSITIVE_LIMIT
        if self.home is not None and (q >= self.home if self.home_above else q < self.home):
            bits |= DI_HOME
        return bits


def parse_switches(row, where: str, source: str) -> Switches:
    """One joint's ``switches`` mapping (degrees) -> :class:`Switches`; errors name the key."""
    if row is None:
        return Switches()
    if not isinstance(row, dict):
        raise RobotFileError(source, [f"{where}: must be a mapping of {', '.join(_KEYS)}"])
    unknown = sorted(set(row) - set(_KEYS))
    if unknown:
        raise RobotFileError(source, [f"{where}.{unknown[0]}: unknown key; expected {', '.join(_KEYS)}"])
    values = {}
    for key in ("home", "negative_limit", "positive_limit"):
        value = row.get(key)
        if value is None:
            values[key] = None
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                or abs(value) > 3600:
            raise RobotFileError(source, [f"{where}.{key}: must be a finite angle in degrees, got {value!r}"])
        values[key] = math.radians(value)
    active = row.get("home_active", "above")
    if active not in ("above", "below"):
        raise RobotFileError(source, [f"{where}.home_active: must be 'above' or 'below', got {active!r}"])
    lo, hi = values["negative_limit"], values["positive_limit"]
    if lo is not None and hi is not None and lo >= hi:
        raise RobotFileError(source, [f"{where}.negative_limit: must be below positive_limit"])
    return Switches(values["home"], active == "above", lo, hi)


def switches_of(robot) -> tuple[Switches, ...]:
    """Each joint's switches from the robot's file (none for a robot not read from a file)."""
    n = len(robot.joints)
    source = robot.description.source
    path = Path(source)
    if not path.is_file():
        return (Switches(),) * n
    raw = load_yaml(path.read_text(encoding="utf-8"))
    rows = raw.get("joints", []) if isinstance(raw, dict) else []
    out = []
    for i in range(n):
        row = rows[i] if i < len(rows) and isinstance(rows[i], dict) else {}
        out.append(parse_switches(row.get("switches"), f"joints[{i}].switches", source))
    return tuple(out)
