"""Alarms: the list (newest first), acknowledge one, reset all; and the controller's event log."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import DataTable, RichLog, Static

from pendant.screens.base import PendantScreen
from pendant.snapshot import Snapshot


class AlarmsScreen(PendantScreen):
    TITLE = "ALARMS"
    AUTO_FOCUS = "#alarm-table"
    BINDINGS = [
        Binding("a", "ack", "Acknowledge"),
        Binding("ctrl+r", "app.reset", "Reset all"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self._shown: tuple = ()

    def compose_body(self) -> ComposeResult:
        with Vertical(id="alarms-body"):
            yield Static("Alarms (A acknowledges the selected one, Ctrl+R resets)", classes="panel-title")
            yield DataTable(id="alarm-table", cursor_type="row", zebra_stripes=True)
            yield Static("Event log", classes="panel-title")
            yield RichLog(id="event-log", max_lines=500, wrap=False, markup=False)

    def on_mount(self) -> None:
        table = self.query_one("#alarm-table", DataTable)
        table.add_column("id", key="id")
        table.add_column("time s", key="time")
        table.add_column("code", key="code")
        table.add_column("axis", key="axis")
        table.add_column("text", key="text")
        table.add_column("status", key="status")

    def on_screen_resume(self) -> None:
        super().on_screen_resume()
        log = self.query_one("#event-log", RichLog)
        log.clear()
        for t, text in list(self.pendant.event_log):
            self.add_log(t, text)

    def add_log(self, t: float, text: str) -> None:
        style = "bold red" if text.startswith("ALARM") else ""
        self.query_one("#event-log", RichLog).write(Text(f"{t:10.3f}  {text}", style=style))

    def show(self, snap: Snapshot) -> None:
        rows = tuple(sorted(snap.alarms, key=lambda a: -a.id))
        if rows == self._shown:
            return
        self._shown = rows
        table = self.query_one("#alarm-table", DataTable)
        cursor = table.cursor_row
        table.clear()
        for a in rows:
            status = ("ACTIVE" if a.active else "cleared") + (" ack" if a.acknowledged else " unack")
            style = "bold red" if a.active and not a.acknowledged else ("yellow" if a.active else "grey62")
            table.add_row(
                str(a.id), f"{a.time:.3f}", a.code, str(a.axis) if a.axis else "-", Text(a.text, style=style), Text(status, style=style), key=str(a.id)
            )
        if rows:
            table.move_cursor(row=min(cursor, len(rows) - 1))

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        """Enter on an alarm acknowledges it (the screen's obvious action)."""
        if event.data_table.id == "alarm-table":
            self.action_ack()

    def action_ack(self) -> None:
        table = self.query_one("#alarm-table", DataTable)
        if not table.row_count:
            self.app.notify("no alarm to acknowledge")
            return
        row_key, _ = table.coordinate_to_cell_key(table.cursor_coordinate)
        self.send("ack_alarm", id=int(str(row_key.value)))
