"""Joint and Cartesian readouts (from drive feedback, as the controller reports it)."""

from __future__ import annotations

from typing import Sequence

from rich.text import Text
from pendant.snapshot import CARTESIAN_NAMES, RobotInfo, Snapshot
from pendant.widgets.live_text import LiveText


def as_read(value: float, digits: int) -> float:
    """``value`` rounded as the readout prints it, without a negative zero: a joint at rest
    whose velocity noise is -0.04 deg/s reads 0.0, as on a vendor pendant, not -0.0."""
    return round(value, digits) + 0.0


def limit_bar(value: float, lo: float, hi: float, width: int = 18) -> Text:
    """``[----|----]``-style bar with the value's place between the limits; red near a limit."""
    if hi <= lo:
        return Text("")
    share = min(1.0, max(0.0, (value - lo) / (hi - lo)))
    pos = int(round(share * (width - 1)))
    near = share < 0.05 or share > 0.95
    bar = Text("▕", style="grey50")
    bar.append("─" * pos, style="grey50")
    bar.append("●", style="bold red" if near else "bold cyan")
    bar.append("─" * (width - 1 - pos), style="grey50")
    bar.append("▏", style="grey50")
    return bar


class JointReadout(LiveText):
    """J1..J6: position (deg), where it is between its limits, velocity (deg/s)."""

    def show(self, snap: Snapshot, robot: RobotInfo | None, highlight: int | None = None) -> None:
        key = (tuple(round(q, 2) for q in snap.joints), tuple(round(v, 1) for v in snap.joint_velocities), robot is not None, highlight, self.size.width)
        if key == self._key:
            return
        # plain lines, not a rich Table: this repaints ten times a second while the arm moves
        limits = robot is not None and len(robot.joints) >= len(snap.joints)
        bar_width = max(6, min(40, (self.size.width or 50) - (1 + 4 + 10 + 9) - 4 - 2))
        t = Text(no_wrap=True, overflow="crop")
        t.append(" axis       deg  ", style="bold")
        if limits:
            t.append("limits".center(bar_width + 2), style="bold")
        t.append("    deg/s", style="bold")
        for i, (q, qd) in enumerate(zip(snap.joints, snap.joint_velocities)):
            name = robot.joints[i].name if limits else f"J{i + 1}"
            t.append("\n ")
            t.append(f"{name:<4}", style="bold reverse" if highlight == i else "bold")
            t.append(f" {as_read(q, 2):9.2f}  ")
            if limits:
                t.append_text(limit_bar(q, robot.joints[i].min, robot.joints[i].max, bar_width))
            t.append(f" {as_read(qd, 1):8.1f}")
        self.paint(t, key)


class CartesianReadout(LiveText):
    """X Y Z (mm), RX RY RZ (deg, RPY Z-Y-X) of the TCP in the world frame, and TCP speed."""

    def show(self, snap: Snapshot, pose: Sequence[float] | None = None) -> None:
        """``pose``: the point to show (mm, deg) when it is not the controller's TCP in the
        world (pendant.poses: the active tool in the active frame, or the flange)."""
        shown = tuple(float(v) for v in (pose if pose is not None else snap.pose))
        key = (tuple(round(v, 2) for v in shown), round(snap.tcp_speed, 1))
        if key == self._key:
            return
        t = Text(no_wrap=True, overflow="crop")
        t.append("          value", style="bold")
        for name, value in zip(CARTESIAN_NAMES, shown):
            t.append("\n ")
            t.append(f"{name:<3}", style="bold")
            t.append(f" {as_read(value, 2):10.2f}  {'mm' if name in ('X', 'Y', 'Z') else 'deg'}")
        t.append("\n ")
        t.append("v  ", style="bold")
        t.append(f" {as_read(snap.tcp_speed, 1):10.1f}  mm/s")
        self.paint(t, key)
