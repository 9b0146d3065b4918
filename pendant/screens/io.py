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


class IOScreen(PendantScreen):
    """16 digital inputs (buttons that toggle) and 16 digital outputs (lamps)."""

    TITLE = "I/O"
    AUTO_FOCUS = "#di-1"
    BINDINGS = [Binding("up,left", "app.focus_previous", "Prev", show=False), Binding("down,right", "app.focus_next", "Next", show=False)]

    def compose_body(self) -> ComposeResult:
        with Horizontal(id="io-body"):
            with Vertical(classes="io-column"):
                yield Static("Inputs DI (simulated sensors: Enter/click toggles)", classes="panel-title")
                with Grid(id="inputs", classes="io-grid"):
                    for i in range(1, IO_CHANNELS + 1):
                        yield Button(f"DI[{i}] off", id=f"di-{i}", compact=True, classes="io-in")
            with Vertical(classes="io-column"):
                yield Static("Digital outputs DO (set by programs)", classes="panel-title")
                with Grid(id="outputs", classes="io-grid"):
                    for i in range(1, IO_CHANNELS + 1):
                        yield Static(f"DO[{i}] ○", id=f"do-{i}", classes="io-out")

    def show(self, snap: Snapshot) -> None:
        for i, value in enumerate(snap.inputs, start=1):
            button = self.query_one(f"#di-{i}", Button)
            label = f"DI[{i}] {'ON' if value else 'off'}" + (" cell" if i in snap.driven_inputs else "")
            if str(button.label) != label:
                button.label = label
            button.set_class(value, "-on")
        for i, value in enumerate(snap.outputs, start=1):
            lamp = self.query_one(f"#do-{i}", Static)
            lamp.update(f"DO[{i}] {'●' if value else '○'}")
            lamp.set_class(value, "-on")

    def on_button_pressed(self, event: Button.Pressed) -> None:
        button_id = event.button.id or ""
        if button_id.startswith("di-"):
            index = int(button_id.removeprefix("di-"))
            self.send("set_input", index=index, value=not self.snapshot.inputs[index - 1])
