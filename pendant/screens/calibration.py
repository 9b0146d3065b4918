"""Tool and user-frame calibration: the jog screen with a wizard walking through the touches.

The methods of the vendor pendants (docs/teach.md): "TCP, 4 points" (the tool tip touches one
fixed point from four or more clearly different orientations), "TCP and Z, X" (two more poses
give the tool's orientation) and "frame, 3 points" (origin, a point on +X, a point in the XY
plane). The operator jogs with the jog keys of F2 (all of them work here), Enter records the
pose of each touch (``record_touch``), C calculates and shows the error in mm (and a warning
when the orientations are too alike), Ctrl+S saves the result under a name in tools.yaml.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.widgets import Static

from pendant.screens.dialogs import ChoiceDialog, NameDialog
from pendant.screens.jog import JogScreen
from pendant.widgets.readouts import as_read

#: The methods, in the order M cycles through them: (key, title, the touches' names).
METHODS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("tcp", "TCP, 4 points", ("touch 1", "touch 2", "touch 3", "touch 4")),
    ("tcp_zx", "TCP and Z, X", ("touch 1", "touch 2", "touch 3", "touch 4", "Z", "X")),
    ("frame", "frame, 3 points", ("origin", "X point", "XY point")),
)
MAX_TOUCHES = 16   # the controller's limit for a TCP

HINTS = {
    "touch 1": "jog the tool tip onto the fixed reference point (a spike), then Enter",
    "touch": "touch the same point from a clearly different orientation (tilt 30° or more), Enter",
    "Z": "from the last touch, move the robot (keeping the orientation) so that the reference point lies on the tool's +Z axis, at least 10 mm away, Enter",
    "X": "from the last touch, move it so that the reference point lies on the tool's +X axis, at least 10 mm away, Enter",
    "origin": "jog the TCP onto the frame's origin, Enter",
    "X point": "jog the TCP onto a point on the frame's +X axis (50 mm or more from the origin), Enter",
    "XY point": "jog the TCP onto a point in the XY plane on the +Y side, Enter",
}


def result_pose_text(result: dict[str, Any]) -> str:
    """The calibrated frame (origin and orientation) or tool, one line in mm and degrees."""
    kind = "frame" if "frame" in result else "tool"
    values = result.get(kind)
    if not (isinstance(values, list) and len(values) == 6):
        return ""
    x, y, z, rx, ry, rz = (as_read(float(v), 2) for v in values)
    where = "origin" if kind == "frame" else "TCP"
    return (f" {kind}: {where} ({x:.2f}, {y:.2f}, {z:.2f}) mm · orientation RX {rx:.2f} RY {ry:.2f} RZ {rz:.2f} deg "
            "(RPY Z-Y-X)")


@dataclass
class Wizard:
    """Where the operator is in a calibration: the method and the recorded touches."""

    method: int = 0
    touches: list[list[float]] = field(default_factory=list)   # joints [deg] per touch
    result: dict[str, Any] | None = None
    frame_tool: str | None = None   # the named tool that touched a frame's points (None: the robot's)
    active_tool: str | None = None  # the tool active on the jog screen (U) when K opened this screen

    @property
    def key(self) -> str:
        return METHODS[self.method][0]

    @property
    def title(self) -> str:
        return METHODS[self.method][1]

    @property
    def names(self) -> tuple[str, ...]:
        return METHODS[self.method][2]

    def next_name(self) -> str | None:
        """The touch Enter records next (a TCP takes more than four touches), None when full."""
        n = len(self.touches)
        if n < len(self.names):
            return self.names[n]
        if self.key == "tcp" and n < MAX_TOUCHES:
            return f"touch {n + 1}"
        return None

    def hint(self) -> str:
        name = self.next_name()
        if name is None:
            return "all touches recorded: C calculates, Backspace drops the last touch"
        return f"{name}: " + HINTS.get(name, HINTS["touch"])

    @property
    def ready(self) -> bool:
        return len(self.touches) >= len(self.names)

    def cycle_method(self) -> None:
        self.method = (self.method + 1) % len(METHODS)
        self.touches.clear()
        self.result = None

    def record(self, joints: list[float]) -> None:
        if self.next_name() is None:
            raise ValueError("all touches are recorded: C calculates, Backspace drops the last one")
        self.touches.append([float(v) for v in joints])
        self.result = None

    def drop_last(self) -> None:
        if self.touches:
            self.touches.pop()
            self.result = None

    def command(self, save_as: str | None = None) -> tuple[str, dict[str, Any]]:
        """The calibrate command and its arguments for the recorded touches."""
        if not self.ready:
            raise ValueError(f"{self.title} needs {len(self.names)} touches; {len(self.touches)} recorded")
        if self.key == "frame":
            origin, on_x, in_xy = self.touches[:3]
            return "calibrate_frame", {"origin": origin, "on_x": on_x, "in_xy": in_xy, "tool": self.frame_tool, "save_as": save_as}
        if self.key == "tcp_zx":
            return "calibrate_tool", {"touches": self.touches[:4], "z": self.touches[4], "x": self.touches[5], "save_as": save_as}
        return "calibrate_tool", {"touches": list(self.touches), "save_as": save_as}

    def describe(self) -> Text:
        t = Text()
        t.append(f" CALIBRATION: {self.title} ", style="bold reverse")
        t.append("   M method · Enter record · Backspace drop last · C calculate · Ctrl+S save · Ctrl+W close\n")
        if self.key == "frame":
            t.append(f" touched with tool: {self.frame_tool or 'the robot tool (TOOL0)'}\n")
        else:
            t.append(f" active tool: {self.active_tool or 'the robot tool (TOOL0)'} (a TCP calibration finds the "
                     "tool from the flange: the active one is not used)\n")
        for i, joints in enumerate(self.touches):
            name = self.names[i] if i < len(self.names) else f"touch {i + 1}"
            t.append(f" {name:>8}: J " + " ".join(f"{v:8.2f}" for v in joints) + "\n")
        t.append(" next: " + self.hint() + "\n", style="bold")
        if self.result is not None:
            r = self.result
            warn = r.get("warning")
            t.append(" result: " + str(r.get("summary", "")) + "\n", style="bold yellow" if warn else "bold green")
            t.append(result_pose_text(r) + "\n", style="bold")
        return t


class CalibrationScreen(JogScreen):
    """Jog and record the touches of a tool or frame calibration (see the module docstring)."""

    TITLE = "CALIBRATE"
    BINDINGS = [
        Binding("enter", "record", "Record", priority=True),
        Binding("backspace", "drop_last", "Drop last", show=False),
        Binding("m", "method", "Method"),
        Binding("c", "calculate", "Calculate"),
        Binding("ctrl+s", "save", "Save"),
        Binding("ctrl+w", "close", "Close"),
    ]

    def __init__(self, active_tool: str | None = None) -> None:
        super().__init__()
        self.wizard = Wizard(frame_tool=active_tool, active_tool=active_tool)
        self._save_after_check = False   # Ctrl+S before C: calculate, then ask as after C

    def compose_body(self) -> ComposeResult:
        yield from super().compose_body()
        yield Static(id="calibration-panel")

    def on_mount(self) -> None:   # (Textual runs JogScreen.on_mount too)
        panel = self.query_one("#calibration-panel", Static)
        panel.styles.height = "auto"
        panel.styles.border_top = ("solid", "yellow")
        self.refresh_panel()

    def refresh_panel(self) -> None:
        for panel in self.query("#calibration-panel").results(Static):
            panel.update(self.wizard.describe())

    # -- actions ----------------------------------------------------------------------------
    def action_method(self) -> None:
        self.wizard.cycle_method()
        self.refresh_panel()

    def action_drop_last(self) -> None:
        self.wizard.drop_last()
        self.refresh_panel()

    def action_close(self) -> None:
        self.action_jog_stop()
        self.app.pop_screen()

    def action_record(self) -> None:
        if self.wizard.next_name() is None:
            self.app.notify(self.wizard.hint(), severity="warning")
            return
        self.send("record_touch", what="record", tag="recorded")

    def done_recorded(self, data: dict[str, Any], _: dict[str, Any]) -> None:
        name = self.wizard.next_name()
        if name is None:
            return
        self.wizard.record(data.get("joints", []))
        self.refresh_panel()
        self.app.notify(f"{name} recorded", timeout=2)

    def action_calculate(self) -> None:
        self._calibrate(None)

    def action_save(self) -> None:
        """Save the result under a name; a result with a warning is saved only when the
        operator says so (calculated first if C was not pressed)."""
        if not self.wizard.ready:
            self.app.notify(self.wizard.hint(), severity="warning")
            return
        if self.wizard.result is None:
            self._save_after_check = True
            self._calibrate(None)
            return
        warning = self.wizard.result.get("warning")
        if warning:
            self.app.push_screen(ChoiceDialog("The result has a warning", f"{warning}. Save it anyway?",
                                              [("save", "Save anyway", "s"), ("cancel", "Cancel", "c")]),
                                 lambda choice: choice == "save" and self._ask_name())
        else:
            self._ask_name()

    def _ask_name(self) -> None:
        kind = "frame" if self.wizard.key == "frame" else "tool"
        self.app.push_screen(NameDialog(f"Save the {kind} as (tools.yaml)", placeholder="e.g. gripper" if kind == "tool" else "e.g. table"),
                             lambda name: name and self._calibrate(name))

    def _calibrate(self, save_as: str | None) -> None:
        try:
            name, args = self.wizard.command(save_as)
        except ValueError as exc:
            self.app.notify(str(exc), severity="warning")
            return
        self.send(name, tag="calibrated", **args)

    def done_calibrated(self, data: dict[str, Any], request: dict[str, Any]) -> None:
        self._calibrated(data, request.get("save_as"))
        if self._save_after_check and request.get("save_as") is None:
            self._save_after_check = False
            self.action_save()

    def failed_calibrated(self, _: str) -> None:
        self._save_after_check = False

    def _calibrated(self, data: dict[str, Any], save_as: str | None) -> None:
        self.wizard.result = data
        if save_as and self.wizard.key != "frame":
            self.wizard.frame_tool = save_as       # a frame touched next uses the tool just saved
        self.refresh_panel()
        if data.get("warning"):
            self.app.notify(str(data["warning"]), title="calibration", severity="warning", timeout=10)
        if save_as:
            self.app.notify(f"saved {save_as} in tools.yaml", timeout=4)
