"""I/O: toggle the simulated inputs, watch the outputs the program sets.

Inputs the controller's cell file drives (simulated peripherals) are labelled ``cell``: the
cell sets them in answer to the outputs; a toggle here lasts until the cell changes them again."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Grid, Horizontal, Vertical
from textual.widgets import Button, Static

from pendant.screens.base import PendantScreen
from pendant.snapshot import IO_CHANNELS, Snapshot
from pendant.widgets.live_text import LiveText


class IOScreen(PendantScreen):
    """16 digital inputs (buttons that toggle) and 16 digital outputs (lamps)."""

    TITLE = "I/O"
    AUTO_FOCUS = "#di-1"
    BINDINGS = [
        Binding("up", "move(0, -1)", "Up", show=False),
        Binding("down", "move(0, 1)", "Down", show=False),
        Binding("left", "move(-1, 0)", "Left", show=False),
        Binding("right", "move(1, 0)", "Right", show=False),
    ]

    def compose_body(self) -> ComposeResult:
        with Horizontal(id="io-body"):
            with Vertical(classes="io-column"):
                yield Static("Inputs DI (Enter toggles)", classes="panel-title")
                with Grid(id="inputs", classes="io-grid"):
                    for i in range(1, IO_CHANNELS + 1):
                        yield Button(f"DI[{i}] off", id=f"di-{i}", compact=True, classes="io-in")
            with Vertical(classes="io-column"):
                yield Static("Outputs DO (set by programs)", classes="panel-title")
                with Grid(id="outputs", classes="io-grid"):
                    for i in range(1, IO_CHANNELS + 1):
                        yield LiveText(f"DO[{i}] ○", id=f"do-{i}", classes="io-out")

    def action_move(self, dx: int, dy: int) -> None:
        """Move the focus in the inputs grid as it is drawn: up/down a row, left/right a column."""
        focused = self.focused
        if focused is None or not (focused.id or "").startswith("di-"):
            self.query_one("#di-1").focus()
            return
        columns = self.query_one("#inputs", Grid).styles.grid_size_columns or 1
        index = int(focused.id.removeprefix("di-")) - 1
        row, column = divmod(index, columns)
        row, column = row + dy, column + dx
        target = row * columns + column
        if 0 <= column < columns and 0 <= target < IO_CHANNELS:
            self.query_one(f"#di-{target + 1}").focus()

    def show(self, snap: Snapshot) -> None:
        for i, value in enumerate(snap.inputs, start=1):
            button = self.query_one(f"#di-{i}", Button)
            label = f"DI[{i}] {'ON' if value else 'off'}" + (" cell" if i in snap.driven_inputs else "")
            if str(button.label) != label:
                button.label = label
            button.set_class(value, "-on")
        for i, value in enumerate(snap.outputs, start=1):
            lamp = self.query_one(f"#do-{i}", LiveText)
            if lamp.paint(f"DO[{i}] {'●' if value else '○'}"):
                lamp.set_class(value, "-on")

    def on_button_pressed(self, event: Button.Pressed) -> None:
        button_id = event.button.id or ""
        if button_id.startswith("di-"):
            index = int(button_id.removeprefix("di-"))
            self.send("set_input", index=index, value=not self.snapshot.inputs[index - 1])
