"""The status bar at the top of every screen, and the red E-stop button in it."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.message import Message
from textual.reactive import reactive
from textual.widgets import Button, Static

from pendant.snapshot import Snapshot

STATE_STYLES = {
    "idle": "bold green",
    "jogging": "bold cyan",
    "running": "bold bright_green",
    "held": "bold yellow",
    "fault": "bold white on red",
    "estop": "bold white on red",
    "servo_off": "bold grey70",
    "booting": "bold grey50",
}
STATE_LABELS = {"servo_off": "SERVO OFF", "estop": "E-STOP"}


def status_text(snap: Snapshot, screen_title: str, in_control: bool, link: str = "connected") -> Text:
    """One line: screen, mode, state, override, program and line, alarms, cycle and bus health."""
    t = Text(no_wrap=True, overflow="ellipsis")
    t.append(f" {screen_title} ", style="bold black on grey70")
    if not snap.connected:
        if link == "reconnecting":
            t.append("  RECONNECTING ", style="bold black on yellow")
            t.append(" the controller is gone; the pendant tries again by itself")
        else:
            t.append("  NOT CONNECTED ", style="bold white on red")
        return t
    t.append(f" {snap.mode} ", style="bold black on yellow" if snap.mode != "AUTO" else "bold black on dodger_blue1")
    t.append(" ")
    t.append(f" {STATE_LABELS.get(snap.state, snap.state.upper())} ", style=STATE_STYLES.get(snap.state, "bold"))
    t.append(f" {snap.override:.0f}%", style="bold")
    if snap.program:
        line = f":{snap.line}" if snap.line is not None else ""
        t.append(f" {snap.program}{line}", style="bold")
        if snap.program_state not in ("none", ""):
            t.append(f" {snap.program_state}")
    active = len(snap.active_alarms)
    t.append(" ")
    t.append(f" ALM {active} ", style="bold white on red" if active else "grey62")
    t.append(" ")
    t.append("SRV" if snap.servo else "srv off", style="bold green" if snap.servo else "grey62")
    t.append(" ")
    enabling_style = {"enabled": "bold black on green", "panic": "bold white on red"}.get(snap.enabling, "bold black on grey70")
    t.append(f" EN {snap.enabling.upper()} ", style=enabling_style)
    bus = snap.bus
    late = 100.0 * bus.late_share
    t.append(f" late {late:.1f}%", style="bold red" if late > 1.0 else "")
    t.append(f" p99 {bus.jitter_p99_ms:.1f}ms")
    t.append(f" bus {100 * bus.load:.0f}%", style="bold red" if bus.load > 0.8 else "")
    if not in_control:
        t.append("  VIEW ONLY", style="bold magenta")
    return t


class StatusBar(Horizontal):
    """Mode, state, override, program:line, alarm count, cycle and bus health, E-stop button."""

    snapshot: reactive[Snapshot] = reactive(Snapshot, init=False)
    in_control: reactive[bool] = reactive(True, init=False)
    link: reactive[str] = reactive("connected", init=False)

    class EstopPressed(Message):
        """The red button was clicked."""

    def __init__(self, title: str) -> None:
        super().__init__(id="status-bar")
        self.title = title

    def compose(self) -> ComposeResult:
        yield Static(status_text(Snapshot(), self.title, True), id="status-text")
        button = Button("E-STOP", id="estop-button", variant="error", compact=True)
        # never in the focus chain: Enter, Space or Tab must not reach it by accident; the mouse
        # and F12 press it on every screen
        button.can_focus = False
        yield button

    def _refresh_text(self) -> None:
        self.query_one("#status-text", Static).update(status_text(self.snapshot, self.title, self.in_control, self.link))
        button = self.query_one("#estop-button", Button)
        button.label = "E-STOP ■" if self.snapshot.estop else "E-STOP"
        button.set_class(self.snapshot.estop, "pressed")

    def watch_snapshot(self) -> None:
        self._refresh_text()

    def watch_in_control(self) -> None:
        self._refresh_text()

    def watch_link(self) -> None:
        self._refresh_text()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "estop-button":
            event.stop()
            self.post_message(self.EstopPressed())
