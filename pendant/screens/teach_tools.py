"""The teaching tools on the pendant's screens: touch-up and move-to-point on the program screen,
step back and cycle times on the run screen, the calibration screen from the jog screen.

Each is a subclass of the screen it extends (the app uses these in its screen table), so the
screens themselves stay as they are:

- Program (F3), cursor on a motion instruction: Ctrl+F moves the robot to that point (a slow
  joint approach; T1/T2 with the enabling switch held, F9), Ctrl+T stores the current pose into
  that point (touch-up: only that point's line of the POINTS table changes).
- Run (F4): B steps back one instruction along the path just executed (T1/T2, program held);
  S or C go forward again. Under the listing: the last and best cycle time and the time of
  each instruction.
- Jog (F2): U and N choose the active named tool and user frame of tools.yaml (world and tool
  jogs then move its TCP, along the frame's axes); K opens the calibration screen
  (:mod:`pendant.screens.calibration`).
"""

from __future__ import annotations

from typing import Any, Sequence

from textual.app import ComposeResult
from rich.text import Text
from textual.binding import Binding
from textual.widgets import Static

from pendant.intents import Jog as JogIntent, TouchUp
from pendant.screens.calibration import CalibrationScreen
from pendant.screens.jog import JogScreen
from pendant.screens.program import ProgramScreen
from pendant.screens.run import RunScreen
from pendant.poses import is_pose, readout_pose, readout_title
from pendant.snapshot import CARTESIAN_AXES, Snapshot
from pendant.widgets.cycle_times import CycleTimePanel, called_programs


class TeachProgramScreen(ProgramScreen):
    """The program editor with touch-up (Ctrl+T) and move to the point (Ctrl+F)."""

    BINDINGS = [
        Binding("ctrl+t", "touch_up", "Touch-up", show=False, priority=True),
        Binding("ctrl+f", "move_to_point", "Move to point", show=False, priority=True),
    ]

    def _cursor_target(self, what: str) -> dict[str, Any] | None:
        """program, line and column under the cursor, or None (said why) when the editor
        holds no saved program: the controller works on the file."""
        if self.program_name is None:
            self.app.notify("open a program first (Ctrl+O)", severity="warning")
            return None
        if self.dirty:
            self.app.notify(f"{what}: save the program first (Ctrl+S); the controller works on the saved file", severity="warning")
            return None
        row, column = self.editor.cursor_location
        return {"program": self.program_name, "line": row + 1, "column": column + 1}

    def action_move_to_point(self) -> None:
        target = self._cursor_target("move to point")
        if target is not None:
            self.send("move_to_point", done=f"moving to the point of line {target['line']} (slow approach, {{duration:.1f}} s; "
                                             "F9 lets go to stop)", **target)

    def action_touch_up(self) -> None:
        target = self._cursor_target("touch-up")
        if target is not None:
            self.post_message(TouchUp(target["program"], target["line"], target["column"], reply_to=self))

    def done_touched(self, data: dict[str, Any], request: dict[str, Any]) -> None:
        if self.program_name == request["program"]:
            self._loaded(request["program"], str(data.get("text", "")), True)


class TeachRunScreen(RunScreen):
    """The run screen with step back (B) and the cycle-time panel."""

    BINDINGS = [Binding("b", "step_back", "Step back", show=False)]

    def compose_body(self) -> ComposeResult:
        yield from super().compose_body()
        yield CycleTimePanel(id="cycle-times")

    def __init__(self) -> None:
        super().__init__()
        self.called: dict[str, list[str]] = {}   # the text lines of the programs the cycle CALLed
        self._asked: set[str] = set()

    def show(self, snap: Snapshot) -> None:
        super().show(snap)
        if snap.program and snap.program == self.listing_program:
            for name in called_programs(snap.cycle_time, snap.program) - self._asked:
                self._asked.add(name)
                self.send("read_program", program=name, tag="called", quiet=True)
            self.query_one(CycleTimePanel).show_cycle(snap.cycle_time, self.listing.document.lines, snap.program, self.called)

    def done_called(self, data: dict[str, Any], request: dict[str, Any]) -> None:
        self.called[str(request["program"])] = str(data.get("text", "")).splitlines()

    def action_step_back(self) -> None:
        self.send("step_back", done="stepping back to line {line}")


class TeachJogScreen(JogScreen):
    """The jog screen with the active named tool (U) and user frame (N) of tools.yaml, and K:
    the tool and frame calibration screen."""

    BINDINGS = [
        Binding("k", "calibrate", "Calibrate", show=False),
        Binding("u", "next_named('tools')", "Tool", show=False),
        Binding("n", "next_named('frames')", "User frame", show=False),
        Binding("v", "toggle_flange", "TCP/flange", show=False),
    ]

    def __init__(self) -> None:
        super().__init__()
        self.named: dict[str, str | None] = {"tools": None, "frames": None}
        self._next_kind = "tools"   # what U or N asked the tool list for
        self.values: dict[str, dict[str, list[float]]] = {"tools": {}, "frames": {}}   # list_tools' values
        self.flange = False   # V: the readout shows the flange instead of the TCP

    def compose_body(self) -> ComposeResult:
        yield from super().compose_body()
        yield Static(id="jog-named")

    def on_mount(self) -> None:   # (Textual runs JogScreen.on_mount too)
        panel = self.query_one("#jog-named", Static)
        panel.styles.display = "none"
        panel.styles.height = "auto"
        panel.styles.padding = (0, 1)

    def action_calibrate(self) -> None:
        self.action_jog_stop()
        self.app.push_screen(CalibrationScreen(self.named["tools"]))

    def action_next_named(self, kind: str) -> None:
        """Cycle the active tool (or user frame) through the robot's own and tools.yaml's."""
        self._next_kind = kind
        self.send("list_tools", tag="tools")

    def done_tools(self, data: dict[str, Any], _: dict[str, Any]) -> None:
        kind = self._next_kind
        self.values = {k: {row["name"]: row["values"] for row in data.get(k, []) if is_pose(row.get("values"))}
                       for k in ("tools", "frames")}
        names = [None] + [row["name"] for row in data.get(kind, [])]
        current = self.named[kind] if self.named[kind] in names else None
        self.named[kind] = names[(names.index(current) + 1) % len(names)]
        self._named_changed()

    def shown_pose(self, snap: Snapshot) -> Sequence[float] | None:
        """The active tool's TCP (or the flange, V) in the active user frame (pendant.poses)."""
        tool, frame = self.named["tools"], self.named["frames"]
        robot = self.pendant.robot
        if robot is None or not snap.connected or not (tool or frame or self.flange):
            return None
        return readout_pose(snap.pose, robot.tool, self.values["tools"].get(tool or ""), self.values["frames"].get(frame or ""),
                            self.flange)

    def _show_readout_title(self) -> None:
        self.query_one("#cart-title", Static).update(readout_title(self.named["tools"], self.named["frames"], self.flange))

    def action_toggle_flange(self) -> None:
        """V: the readout shows the flange, V again the active tool's TCP."""
        self.flange = not self.flange
        self._show_readout_title()
        self.show(self.snapshot)

    def _named_changed(self) -> None:
        self.action_jog_stop()
        self._show_readout_title()
        tool, frame = self.named["tools"], self.named["frames"]
        panel = self.query_one("#jog-named", Static)
        panel.styles.display = "block" if tool or frame else "none"
        panel.update(Text(f"active tool: {tool or 'robot tool'} (U) · user frame: {frame or 'world'} (N): "
                          "world jogs move along the frame's axes, world and tool jogs about the tool's TCP", style="bold"))

    def action_jog(self, axis: int, sign: int) -> None:
        tool, frame = self.named["tools"], self.named["frames"]
        if tool is None and frame is None or self.frame == "joint":
            super().action_jog(axis, sign)
            return
        self.last_axis = axis
        args = {"frame": self.frame, "axis": CARTESIAN_AXES[axis - 1], "direction": sign, "speed": float(self.speed),
                "tool": tool, "user_frame": frame}
        if self.incremental:
            self.send("jog", mode="incremental", step=self.step, **args)
        else:
            self.post_message(JogIntent({"mode": "continuous", **args}))
