"""The drives screen's line of collision supervision: the sensitivity in force and the
sensitivity map now, "the smallest force at the TCP that supervision detects" (``collision_map``).

A residual observer has directions it cannot see well in a pose: the map gives, along each
world axis, the smallest force [N] at the active tool's TCP that trips supervision, and the
weakest direction of all (the force any direction is sure to be detected at). The map changes
with the pose, the payload and the sensitivity: it is asked for again when one of them changed,
at most every MAP_PERIOD (its figures are a reader's, and each costs the controller a model
evaluation).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from rich.text import Text

#: Least seconds between two asks for the map (once a second at most, and only on a change).
MAP_PERIOD = 1.0
#: A joint move smaller than this [deg] leaves the map as it was.
POSE_STEP = 0.1


def _newtons(value: Any) -> float | None:
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) and value >= 0 else None


def percent_text(in_force: Any) -> str:
    """``100 %``, or ``80-100 %`` when the axes differ, from the six percentages in force."""
    values = [float(v) for v in in_force or () if isinstance(v, (int, float)) and math.isfinite(v)]
    if not values:
        return "? %"
    lo, hi = min(values), max(values)
    return f"{lo:g} %" if lo == hi else f"{lo:g}-{hi:g} %"


def map_text(data: Mapping[str, Any] | None, error: str | None = None) -> Text:
    """One line: the sensitivity and the smallest detectable force at the TCP now."""
    t = Text(no_wrap=True, overflow="ellipsis")
    t.append("Collision  ", style="bold")
    if data is None:
        t.append(error or "asking the controller ...", style="yellow" if error else "grey50")
        return t
    t.append(percent_text(data.get("in_force")), style="bold")
    weakest = _newtons(data.get("weakest_n"))
    if weakest is None:
        t.append("  BLIND at the TCP in a direction", style="bold red")
    else:
        t.append("  detected at the TCP from ")
        t.append(f"{weakest:.0f} N", style="bold")
        t.append(" in any direction")
    axes = data.get("directions_n") or {}
    parts = []
    for axis in "xyz":
        forces = [_newtons(axes.get(f"{sign}{axis}")) for sign in "+-"]
        known = [f for f in forces if f is not None]
        parts.append(f"{axis} {max(known):.0f}" if len(known) == 2 else f"{axis} blind")
    t.append(f" ({', '.join(parts)} N)")
    return t
