"""Joint and Cartesian readouts (from drive feedback, as the controller reports it)."""

from __future__ import annotations

from rich.table import Table
from rich.text import Text
from textual.widgets import Static

from pendant.snapshot import CARTESIAN_NAMES, RobotInfo, Snapshot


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


class JointReadout(Static):
    """J1..J6: position (deg), where it is between its limits, velocity (deg/s)."""

    def show(self, snap: Snapshot, robot: RobotInfo | None, highlight: int | None = None) -> None:
        table = Table(box=None, expand=False, padding=(0, 1), show_edge=False)
        table.add_column("axis", style="bold", width=4)
        table.add_column("deg", justify="right", width=9)
        limits = robot is not None and len(robot.joints) >= len(snap.joints)
        # the bar takes what the three number columns (and their padding) leave
        bar_width = max(6, min(40, (self.size.width or 50) - (4 + 9 + 8) - 2 * 4 - 2 - 2))
        if limits:
            table.add_column("limits", justify="center", width=bar_width + 2)
        table.add_column("deg/s", justify="right", width=8)
        for i, (q, qd) in enumerate(zip(snap.joints, snap.joint_velocities)):
            name = robot.joints[i].name if limits else f"J{i + 1}"
            style = "reverse" if highlight == i else ""
            cells = [Text(name, style=style), f"{q:9.2f}"]
            if limits:
                cells.append(limit_bar(q, robot.joints[i].min, robot.joints[i].max, bar_width))
            table.add_row(*cells, f"{qd:8.1f}")
        self.update(table)


class CartesianReadout(Static):
    """X Y Z (mm), RX RY RZ (deg, RPY Z-Y-X) of the TCP in the world frame, and TCP speed."""

    def show(self, snap: Snapshot) -> None:
        table = Table(box=None, expand=False, padding=(0, 1), show_edge=False)
        table.add_column("", style="bold", width=3)
        table.add_column("value", justify="right", width=10)
        table.add_column("", width=4)
        for name, value in zip(CARTESIAN_NAMES, snap.pose):
            table.add_row(name, f"{value:10.2f}", "mm" if name in ("X", "Y", "Z") else "deg")
        table.add_row("v", f"{snap.tcp_speed:10.1f}", "mm/s")
        self.update(table)
