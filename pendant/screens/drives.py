"""Drives & bus: CiA 402 state, holding brake, following error and torque (% of rated) per axis;
the payload the controller assumes; bus health; a frame monitor.

Below 90 columns the bus health folds into one line under the table, so that every column of the
table stays in view at 80x24.
"""

from __future__ import annotations

import time
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import DataTable, Input, Static

from pendant.screens.base import PendantScreen
from pendant.screens.dialogs import PercentDialog
from pendant.snapshot import Snapshot
from controller.runtime.wire.frame_filter import MAX_ROWS
from pendant.widgets.frame_monitor import FrameMonitor
from pendant.widgets.collision_map import MAP_PERIOD, POSE_STEP, map_text, percent_text
from pendant.widgets.live_text import LiveText

STATE_COLORS = {"OPERATION_ENABLED": "green", "FAULT": "bold red", "FAULT_REACTION_ACTIVE": "bold red", "QUICK_STOP_ACTIVE": "yellow"}
#: How each holding-brake state reads (the controller's word -> shown text, style).
BRAKE_WORDS = {"closed": ("closed", ""), "releasing": ("releasing", "yellow"), "open": ("open", "green"),
               "fault": ("FAULT", "bold red"), "?": ("-", "")}
#: Least seconds between two drawings of the figures that change with every state (following
#: error, torque, bus counters): a person reads them at this pace, and each drawing of the
#: table costs more than the state event itself. A change of a drive's state shows at once.
FIGURES_PERIOD = 1.0
#: Frames per batch asked for before the monitor is laid out (then: its rows).
ROWS_UNKNOWN = 40
COLUMNS = (("ax", "axis"), ("CiA 402 state", "CiA 402 state"), ("status", "statusword"), ("brake", "brake"),
           ("foll.err °", "foll. err deg"), ("torque %", "torque %"))


def payload_text(snap: Snapshot) -> Text:
    """One line: the payload the controller's dynamics assume (mass, centre of gravity), or none."""
    t = Text()
    t.append("Payload  ", style="bold")
    p = snap.payload
    if p is None:
        t.append("none (empty flange: a program's LOAD sets one)")
    else:
        x, y, z = p.cog
        t.append(f"{p.mass:g} kg", style="bold")
        t.append(f"  CoG ({x:g}, {y:g}, {z:g}) mm in the flange frame")
    return t


def bus_rows(snap: Snapshot, paused: bool) -> list[tuple[str, str, str]]:
    """(label, value, style) of the bus health panel."""
    bus = snap.bus
    return [
        ("load", f"{100 * bus.load:.1f} %", "bold red" if bus.load > 0.8 else ""),
        ("frames/s", f"{bus.frames_per_s:.0f}", ""),
        ("cycles", f"{bus.cycles:d}", ""),
        ("late", f"{bus.late_cycles:d} ({100 * bus.late_share:.1f}%)", "bold red" if bus.late_share > 0.01 else ""),
        ("p99 jit.", f"{bus.jitter_p99_ms:.3f} ms", ""),
        ("monitor", "PAUSED" if paused else "live", "yellow" if paused else "green"),
    ]


class DrivesScreen(PendantScreen):
    TITLE = "DRIVES"
    AUTO_FOCUS = "#drive-table"
    HORIZONTAL_BREAKPOINTS = [(0, "-narrow"), (90, "-wide")]
    BINDINGS = [
        Binding("slash", "focus_filter", "Filter"),
        Binding("space", "pause", "Pause mon."),
        Binding("ctrl+l", "clear", "Clear mon."),
        Binding("ctrl+f", "inject", "Inject fault"),
        Binding("c", "sensitivity", "Collision %"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self._drives_shown: dict[str, object] = {}
        self._discrete: tuple = ()            # (axis, state, statusword, brake) as last drawn
        self._figures_at = float("-inf")      # monotonic time the figures were last drawn
        self._later = None                    # timer drawing the newest figures when their period is up
        self.figures_time: float | None = None  # controller time of the state whose figures are drawn
        self.collision_map: dict | None = None  # the controller's last collision_map reply
        self._map_key: tuple | None = None      # (pose, payload) the map was asked for
        self._map_asked = float("-inf")         # monotonic time of the last ask
        self._map_waiting = False
        self._asked: tuple[str, int] | None = None   # (filter, rows) the controller monitors for this screen
        self._left_out_base = 0                       # the controller's left-out count at the last clear
        self._left_out: Any = None                    # the controller's count in the last batch

    def compose_body(self) -> ComposeResult:
        with Vertical(id="drives-body"):
            with Horizontal(id="drives-top"):
                with Vertical(id="drives-left"):
                    yield DataTable(id="drive-table", cursor_type="row")
                    yield LiveText(id="payload")
                    yield LiveText(map_text(None), id="collision-map")
                yield LiveText(id="bus-health")
            with Horizontal(id="monitor-bar"):
                yield Static("CAN monitor  filter:", classes="panel-title", id="monitor-label")
                yield Input(placeholder="none: all frames (/ types one, e.g. 181:7FF or 080~7FF)", id="frame-filter")
                yield LiveText(id="monitor-counts")
            yield FrameMonitor(id="frame-monitor", on_redraw=self._paint_counts)

    def on_mount(self) -> None:
        table = self.query_one("#drive-table", DataTable)
        for label, key in COLUMNS:
            table.add_column(label, key=key)  # as wide as the content
        for axis in range(1, 7):
            table.add_row(str(axis), *["-"] * (len(COLUMNS) - 1), key=str(axis))

    def on_resize(self) -> None:
        """The breakpoint may have changed: the bus health is one line or a panel; the monitor's
        rows too (the controller sends as many frames as it shows)."""
        self._discrete = ()   # drawn in full at once
        self.call_after_refresh(self._show, self.snapshot)
        if self.is_current and self._asked is not None:
            self.call_after_refresh(self._ask_frames)

    def on_screen_resume(self) -> None:
        self._map_key = None   # the map of the pose now, not of when the screen was left
        super().on_screen_resume()
        self._asked = None
        self.call_after_refresh(self._ask_frames)   # laid out: the monitor's rows are known

    def on_screen_suspend(self) -> None:
        self._asked = None
        self.send("monitor_frames", quiet=True, on=False)

    def ask_frames_again(self) -> None:
        """Monitor the bus again (a new session after a reconnection monitors nothing)."""
        self._asked = None
        self._ask_frames()

    def _ask_frames(self) -> None:
        """Have the controller monitor the bus for this screen: the frames the filter passes
        (filtered there: the bus's thousands a second never reach the pendant), at most as many
        per state event as the monitor has rows."""
        if not self.is_current:
            return
        monitor = self.query_one(FrameMonitor)
        asked = (monitor.filter_text, max(1, min(monitor.size.height or ROWS_UNKNOWN, MAX_ROWS)))
        if asked != self._asked:
            if self._asked is None or asked[0] != self._asked[0]:
                self._left_out_base = 0   # a new filter: the controller counts from zero
            self._asked = asked
            self.send("monitor_frames", on=True, filter=asked[0], rows=asked[1])

    def add_frames(self, frames: list[dict[str, Any]], counts: dict[str, Any]) -> None:
        for monitor in self.query(FrameMonitor):  # none while the screen is still being composed
            monitor.add(frames)
            if not monitor.paused and counts.get("filter") == monitor.filter_text:
                self._left_out = counts.get("left_out")   # drawn with the monitor's rows, not per batch

    def _paint_counts(self) -> None:
        """The frames the filter passed that the monitor never got (a trace's overrun counter):
        more came between two state events than it has rows."""
        left_out = self._left_out
        if not isinstance(left_out, int) or isinstance(left_out, bool):
            return
        shown = max(0, left_out - self._left_out_base)
        self.query_one("#monitor-counts", LiveText).paint(Text(f"{shown:,} left out".rjust(22), style="yellow" if shown else "grey62"))

    def show(self, snap: Snapshot) -> None:
        """Draw the state: a drive's state, statusword or brake at once, the figures at most
        every FIGURES_PERIOD (the newest of them always shows, by a timer)."""
        now = time.monotonic()
        self._ask_map(snap, now)
        discrete = tuple((d.axis, d.state, d.statusword, d.brake) for d in snap.drives)
        wait = self._figures_at + FIGURES_PERIOD - now
        if discrete == self._discrete and wait > 0:
            if self._later is None:
                self._later = self.set_timer(wait, self._draw_later)
            return
        self._discrete, self._figures_at = discrete, now
        self._draw(snap)

    def _ask_map(self, snap: Snapshot, now: float) -> None:
        """Ask for the collision map when the pose or the payload changed, at most every
        MAP_PERIOD, one ask at a time, only while the screen is shown."""
        key = (tuple(round(q / POSE_STEP) for q in snap.joints), snap.payload)
        if (not self.is_current or self._map_waiting or key == self._map_key or now - self._map_asked < MAP_PERIOD
                or not snap.connected):
            return
        self._map_key, self._map_asked, self._map_waiting = key, now, True
        self.send("collision_map", tag="collision-map", quiet=True)

    def done_collision_map(self, data: dict, request: dict) -> None:
        self._map_waiting = False
        self.collision_map = data
        self.query_one("#collision-map", LiveText).paint(map_text(data))

    def failed_collision_map(self, error: str) -> None:
        self._map_waiting = False
        self.collision_map = None
        self.query_one("#collision-map", LiveText).paint(map_text(None, error.partition(": ")[2] or error))

    def action_sensitivity(self) -> None:
        """Collision supervision's sensitivity: one percentage for every axis or six."""
        shown = (self.collision_map or {}).get("in_force") or [100]
        value = f"{shown[0]:g}" if len(set(shown)) == 1 else ", ".join(f"{v:g}" for v in shown)

        def chosen(percent) -> None:
            if percent is not None:
                self.send("set_collision_sensitivity", percent=percent, tag="sensitivity-set",
                          done=f"collision sensitivity {percent_text(percent if isinstance(percent, list) else [percent])}")

        self.app.push_screen(PercentDialog("Collision sensitivity [%]: one value for every axis or six (J1..J6); "
                                           "100 the default, lower more sensitive, 0 off", value), chosen)

    def done_sensitivity_set(self, data: dict, request: dict) -> None:
        self._map_key = None   # the thresholds changed: the map again, at once
        self._map_asked = float("-inf")
        self._ask_map(self.snapshot, time.monotonic())

    def _draw_later(self) -> None:
        self._later = None
        if self.is_current:
            self.show(self.snapshot)

    def _draw(self, snap: Snapshot) -> None:
        self.figures_time = snap.time
        table = self.query_one("#drive-table", DataTable)
        for d in snap.drives:
            key = str(d.axis)
            shown = (d.state, d.statusword, d.brake, f"{d.following_error:9.4f}", f"{d.torque:7.1f}")
            before = self._drives_shown.get(key)
            if key not in table.rows or before == shown:
                continue  # unchanged rows are not redrawn
            self._drives_shown[key] = shown
            if not isinstance(before, tuple) or before[:3] != shown[:3]:   # words: their width may change
                color = STATE_COLORS.get(d.state, "")
                brake, brake_style = BRAKE_WORDS[d.brake]
                table.update_cell(key, "CiA 402 state", Text(d.state, style=color), update_width=True)
                table.update_cell(key, "statusword", f"0x{d.statusword:04X}", update_width=True)
                table.update_cell(key, "brake", Text(brake, style=brake_style), update_width=True)
            # the figures are formatted to a fixed width: no new column widths to work out
            first = not isinstance(before, tuple)
            if first or before[3] != shown[3]:
                table.update_cell(key, "foll. err deg", shown[3], update_width=first)
            if first or before[4] != shown[4]:
                table.update_cell(key, "torque %", shown[4], update_width=first)
        self.query_one("#payload", LiveText).paint(payload_text(snap))
        self._paint_bus(snap)

    def _paint_bus(self, snap: Snapshot) -> None:
        rows = bus_rows(snap, self.query_one(FrameMonitor).paused)
        t = Text()
        if self.has_class("-narrow"):  # one line under the table
            t.append("Bus", style="bold")
            for label, value, style in rows:
                t.append(f"  {label} ")
                t.append(value, style=style)
        else:
            t.append("Bus", style="bold")
            for label, value, style in rows:
                t.append(f"\n{label:<9}{value:>13}", style=style)
        self.query_one("#bus-health", LiveText).paint(t)

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.input.id != "frame-filter":
            return
        try:
            self.query_one(FrameMonitor).set_filter(event.value)
            event.input.remove_class("-invalid")
            event.input.tooltip = None
        except ValueError as exc:
            event.input.add_class("-invalid")
            event.input.tooltip = str(exc)
            return
        self._ask_frames()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        try:
            self.query_one(FrameMonitor).set_filter(event.value)
        except ValueError as exc:
            self.app.notify(str(exc), severity="error")
        else:
            self._ask_frames()
        self.query_one("#drive-table").focus()

    def action_focus_filter(self) -> None:
        self.query_one("#frame-filter", Input).focus()

    def action_pause(self) -> None:
        monitor = self.query_one(FrameMonitor)
        monitor.paused = not monitor.paused
        self._paint_bus(self.snapshot)

    def action_clear(self) -> None:
        """Clear the monitor and its left-out count (the controller's counters go on)."""
        self.query_one(FrameMonitor).clear()
        counts = self.app.connection.frame_counts
        left_out = counts.get("left_out")
        if counts.get("filter") == self.query_one(FrameMonitor).filter_text and isinstance(left_out, int):
            self._left_out_base = self._left_out = left_out
            self._paint_counts()

    def action_inject(self) -> None:
        table = self.query_one("#drive-table", DataTable)
        self.pendant.ask_inject_fault(table.cursor_row + 1)
