"""The status bar at the top of every screen, and the red E-stop button in it."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.message import Message
from textual.reactive import reactive
from textual.widgets import Button

from pendant.snapshot import Snapshot
from pendant.widgets.live_text import LiveText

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
ESTOP_WIDTH = 12  # cells of the E-STOP button (pendant.tcss #estop-button)


def hold_reason(snap: Snapshot) -> str | None:
    """Why motion stands, in the controller's words, while they are true: a hold by the
    E-stop reads "E-stop pressed" only while the controller reports the E-stop pressed (after a
    reset the program is still held: "after the E-stop")."""
    reason = snap.hold_reason
    if snap.state not in ("held", "fault", "estop") or not reason:
        return None
    if "e-stop" in reason.lower() and not snap.estop:
        return "after the E-stop (released)"
    return reason


def status_segments(snap: Snapshot, screen_title: str, in_control: bool, link: str = "connected") -> list[tuple[int, Text]]:
    """(priority, text) of each field in display order; a higher priority stays longer when
    the line is too narrow: mode, state and the enabling switch go last."""
    def seg(priority: int, text: str, style: str = "") -> tuple[int, Text]:
        return priority, Text(text, style=style)

    out = [seg(6, f" {screen_title} ", "bold black on grey70")]
    if not snap.connected:
        if link == "reconnecting":
            out.append(seg(10, "  RECONNECTING ", "bold black on yellow"))
            out.append(seg(2, " the controller is gone; the pendant tries again by itself"))
        else:
            out.append(seg(10, "  NOT CONNECTED ", "bold white on red"))
        return out
    out.append(seg(10, f" {snap.mode} ", "bold black on yellow" if snap.mode != "AUTO" else "bold black on dodger_blue1"))
    out.append(seg(10, f" {STATE_LABELS.get(snap.state, snap.state.upper())} ", STATE_STYLES.get(snap.state, "bold")))
    reason = hold_reason(snap)
    if reason:
        out.append(seg(3, f" {reason[:40]}", "italic"))
    if not in_control:
        out.append(seg(9, " VIEW ONLY ", "bold magenta"))
    out.append(seg(5, f" {snap.override:.0f}%", "bold"))
    if snap.program:
        line = f":{snap.line}" if snap.line is not None else ""
        state = f" {snap.program_state}" if snap.program_state not in ("none", "") else ""
        out.append(seg(4, f" {snap.program}{line}{state}", "bold"))
    active = len(snap.active_alarms)
    out.append(seg(8 if active else 3, f" ALM {active} ", "bold white on red" if active else "grey62"))
    out.append(seg(7, " SRV" if snap.servo else " srv off", "bold green" if snap.servo else "grey62"))
    enabling_style = {"enabled": "bold black on green", "panic": "bold white on red"}.get(snap.enabling, "bold black on grey70")
    dropped = " (WATCHDOG)" if snap.enabling != "enabled" and snap.enabling_reason == "watchdog" else ""
    out.append(seg(9, f" EN {snap.enabling.upper()}{dropped} ", enabling_style))
    bus = snap.bus
    late = 100.0 * bus.late_share
    out.append(seg(8 if late > 1.0 else 2, f" late {late:.1f}%", "bold red" if late > 1.0 else ""))
    out.append(seg(1, f" p99 {bus.jitter_p99_ms:.1f}ms"))
    out.append(seg(8 if bus.load > 0.8 else 1, f" bus {100 * bus.load:.0f}%", "bold red" if bus.load > 0.8 else ""))
    return out


def status_text(snap: Snapshot, screen_title: str, in_control: bool, link: str = "connected", width: int = 1000) -> Text:
    """One line of at most ``width`` cells: whole fields, the least important dropped first."""
    segments = status_segments(snap, screen_title, in_control, link)
    while len(segments) > 1 and sum(t.cell_len for _, t in segments) > width:
        lowest = min(range(len(segments)), key=lambda i: (segments[i][0], -i))  # the last of the lowest
        del segments[lowest]
    t = Text(no_wrap=True, overflow="crop")
    for _, part in segments:
        t.append_text(part)
    return t


class StatusBar(Horizontal):
    """Mode, state, override, program:line, alarm count, cycle and bus health, E-stop button."""

    snapshot: reactive[Snapshot] = reactive(Snapshot, init=False, repaint=False)
    in_control: reactive[bool] = reactive(True, init=False, repaint=False)
    link: reactive[str] = reactive("connected", init=False, repaint=False)

    class EstopPressed(Message):
        """The red button was clicked."""

    def __init__(self, title: str) -> None:
        super().__init__(id="status-bar")
        self.title = title
        self._estop_shown = False

    def compose(self) -> ComposeResult:
        yield LiveText(status_text(Snapshot(), self.title, True), id="status-text")
        button = Button("E-STOP", id="estop-button", variant="error", compact=True)
        # never in the focus chain: Enter, Space or Tab must not reach it by accident; the mouse
        # and F12 press it on every screen
        button.can_focus = False
        yield button

    def _refresh_text(self) -> None:
        self.query_one("#status-text", LiveText).paint(status_text(self.snapshot, self.title, self.in_control, self.link, self._text_width()))
        if self.snapshot.estop != self._estop_shown:  # a new label means a new layout: only on a change
            self._estop_shown = self.snapshot.estop
            button = self.query_one("#estop-button", Button)
            button.label = "E-STOP ■" if self.snapshot.estop else "E-STOP"
            button.set_class(self.snapshot.estop, "pressed")

    def _text_width(self) -> int:
        return max(10, self.size.width - ESTOP_WIDTH) if self.size.width else 1000

    def on_resize(self) -> None:
        self._refresh_text()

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
