"""Run: the loaded program with its current line marked; run, step, hold, continue, stop."""

from __future__ import annotations

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import Button, Static

from pendant.app_constants import OPERATING_MODES
from pendant.intents import RunProgram
from pendant.screens.base import PendantScreen
from pendant.snapshot import Snapshot
from pendant.widgets.live_text import LiveText
from pendant.widgets.program_editor import ProgramTextArea


class RunScreen(PendantScreen):
    """Execute the loaded program and watch it."""

    TITLE = "RUN"
    AUTO_FOCUS = "#listing"
    BINDINGS = [
        Binding("o", "load", "Load"),
        Binding("r", "run", "Run"),
        Binding("l", "run_from_cursor", "Run from line"),
        Binding("s", "step", "Step"),
        Binding("h", "hold", "Hold"),
        Binding("c", "continue", "Continue"),
        Binding("x", "stop", "Stop"),
        Binding("minus", "app.override(-10)", "Ovr-"),
        Binding("plus,equals_sign", "app.override(10)", "Ovr+"),
        Binding("m", "app.next_mode", "Mode"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self.listing_program: str | None = None
        self._scrolled_to: int | None = None
        self._info_key: tuple | None = None

    def compose_body(self) -> ComposeResult:
        with Horizontal(id="run-body"):
            with Vertical(id="run-main"):
                yield LiveText(id="run-title", classes="panel-title")
                yield ProgramTextArea(read_only=True, soft_wrap=False, id="listing")  # Up/Down step whole lines (run from line)
            with Vertical(id="run-side"):
                yield Static("Mode", classes="panel-title")
                with Horizontal(id="mode-selector"):
                    for mode in OPERATING_MODES:
                        yield Button(mode, id=f"mode-{mode}", compact=True)
                yield Static("Program", classes="panel-title")
                with Vertical(id="run-buttons"):
                    for key, label in (("run", "Run  R"), ("run_from_cursor", "From line  L"), ("step", "Step  S"), ("hold", "Hold  H"), ("continue", "Continue  C"), ("stop", "Stop  X")):
                        yield Button(label, id=f"btn-{key}", compact=True, variant="error" if key == "stop" else "default")
                yield LiveText(id="run-info")

    @property
    def listing(self) -> ProgramTextArea:
        return self.query_one("#listing", ProgramTextArea)

    def on_screen_resume(self) -> None:
        super().on_screen_resume()
        name = self.pendant.snapshot.program or self.pendant.current_program
        if name:
            self._fetch_listing(name)

    def on_mount(self) -> None:
        self._update_title(None)
        # the program pointer marks the line; a blinking cursor redrew the whole listing four
        # times a second while nothing changed (the cursor still shows where L runs from)
        self.listing.cursor_blink = False

    def _update_title(self, snap: Snapshot | None) -> None:
        name = self.listing_program or "(no program: O loads one)"
        state = snap.program_state if snap else ""
        self.query_one("#run-title", LiveText).paint(Text(f"{name}  {state}", style="bold"))

    def _fetch_listing(self, name: str) -> None:
        self.send("read_program", program=name, tag="listing", quiet=True)

    def done_listing(self, data: dict, request: dict) -> None:
        """The program's text (read, or loaded to run): the listing shows it."""
        self._show_listing(str(request.get("program")), str(data.get("text", "")))

    def _show_listing(self, name: str, text: str) -> None:
        self.listing_program = name
        if self.listing.text != text:
            self.listing.load_text(text)
        self.show(self.snapshot)

    def show(self, snap: Snapshot) -> None:
        if snap.program and snap.program != self.listing_program:
            self.listing_program = snap.program
            self._fetch_listing(snap.program)
        marked = snap.line if snap.program == self.listing_program and snap.program_state not in ("none", "ready") else None
        self.listing.set_current_line(marked)
        if marked and marked != self._scrolled_to and marked <= self.listing.document.line_count:  # the listing may still load
            self._scrolled_to = marked
            # rows on screen, not lines: long lines wrap (a wrapped line takes several rows)
            row = self.listing.wrapped_document.location_to_offset((marked - 1, 0)).y
            top = self.listing.scroll_offset.y
            height = max(self.listing.size.height - 2, 1)
            if not top <= row < top + height:
                self.listing.scroll_to(y=max(0, row - 2), animate=False)
        for mode in OPERATING_MODES:
            self.query_one(f"#mode-{mode}", Button).set_class(snap.mode == mode, "-active")
        key = (snap.program_state, snap.line, round(snap.override), round(snap.tcp_speed, 1), snap.enabling, snap.mode, snap.waiting_for, snap.message)
        if key != self._info_key:
            self._info_key = key
            self._show_info(snap)
        self._update_title(snap)

    def _show_info(self, snap: Snapshot) -> None:
        info = Table(box=None, show_header=False, padding=(0, 1))
        info.add_column(style="bold")
        info.add_column()
        info.add_row("state", snap.program_state)
        info.add_row("line", str(snap.line) if snap.line is not None else "-")
        info.add_row("override", f"{snap.override:.0f} %  (- +)")
        info.add_row("TCP speed", f"{snap.tcp_speed:.1f} mm/s")
        info.add_row("enabling", snap.enabling + ("" if snap.mode == "AUTO" else "  (F9)"))
        if snap.waiting_for:
            info.add_row("waiting for", Text(snap.waiting_for, style="bold yellow"))
        if snap.message:
            info.add_row("stopped", Text(snap.message, style="yellow"))
        self.query_one("#run-info", LiveText).paint(info, self._info_key)

    # -- actions ----------------------------------------------------------------------------
    def on_button_pressed(self, event: Button.Pressed) -> None:
        button_id = event.button.id or ""
        if button_id.startswith("mode-"):
            self.pendant.action_set_mode(button_id.removeprefix("mode-"))
        elif button_id.startswith("btn-"):
            self.run_action(button_id.removeprefix("btn-"))

    def action_load(self) -> None:
        def chosen(name: str | None) -> None:
            if name:
                self.send("load_program", program=name, tag="listing")

        self.pendant.pick_program("Load program to run", chosen)

    def _program_to_run(self) -> str | None:
        return self.listing_program or self.pendant.snapshot.program or self.pendant.current_program

    def action_run(self) -> None:
        self._start(None)

    def action_run_from_cursor(self) -> None:
        self._start(self.listing.cursor_location[0] + 1)

    def _start(self, from_line: int | None, step: bool = False) -> None:
        """Run (or step) the program shown; what that needs (a load first or not) is the
        app's to decide (pendant.operations.run_plan)."""
        name = self._program_to_run()
        if name is None:
            self.app.notify("no program: O loads one", severity="warning")
            return
        self.post_message(RunProgram(name, from_line, step, reply_to=self))

    def run_action(self, name: str) -> None:
        getattr(self, f"action_{name}")()

    def action_step(self) -> None:
        """One instruction; from idle it starts the program (loading it first, as run does)."""
        self._start(None, step=True)

    def action_hold(self) -> None:
        self.send("hold")

    def action_continue(self) -> None:
        self.send("continue")

    def action_stop(self) -> None:
        self.send("stop")
