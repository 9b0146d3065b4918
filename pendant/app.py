"""The teach pendant: one Textual app, one screen per mode, one connection to the controller.

Keyboard first: F1-F8 switch screens, F9 toggles the enabling switch, F10 the servo, F12 is the
E-stop on every screen (and the red button in the status bar), Ctrl+R releases the E-stop and
resets, Ctrl+P opens the command palette with the common actions.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterable

from textual.app import App, SystemCommand
from textual.binding import Binding
from textual.reactive import reactive
from textual.screen import ModalScreen, Screen

from pendant.app_constants import OPERATING_MODES, SCREEN_KEYS
from pendant.autosave import Autosave
from pendant.collector import Collector
from pendant.hints import AlarmNotice, alarm_notice, phrase
from pendant.connection import Connection
from pendant.event_log import EventLog
from pendant.intents import Intent, SendCommand, TeachPoint
from pendant.keepalive import raise_priority
from pendant.messages import (AlarmRaised, ConnectionLost, ControlAnswered, FramesReceived, LogReceived, ProgramsListed, Reconnected,
                              Refused, RobotDescribed, StateChanged, SwitchDropped)
from pendant.operations import Operations
from pendant.recovery import Recovery
from pendant.notices import Notices, cause_of
from pendant.palette import ask_inject_fault, pendant_commands
from pendant.screens.alarms import AlarmsScreen
from pendant.screens.base import PendantScreen
from pendant.screens.dialogs import PickDialog
from pendant.screens.drives import DrivesScreen
from pendant.screens.help import HelpScreen
from pendant.screens.io import IOScreen
from pendant.screens.jog import JogScreen
from pendant.screens.program import ProgramScreen
from pendant.screens.run import RunScreen
from pendant.screens.teach_tools import TeachJogScreen, TeachProgramScreen, TeachRunScreen
from pendant.screens.views import ViewsScreen
from pendant.snapshot import RobotInfo, Snapshot
from pendant.widgets.status_bar import StatusBar

DISPLAY_PERIOD = 0.25  # s: figures (positions, torques) show at up to 4 Hz (the controller sends 20 Hz); its words at once
GIL_SWITCH = 0.002  # s: Python's default 5 ms lets a long render hold the enabling refresh back
WATCHDOG_WORDS = "the controller's watchdog released the enabling switch (no refresh for 0.25 s)"
ALARM_NOTICE_TIMEOUT = 30.0  # s a collision's or brake fault's notice stays (an operator may be at the cell)



class PendantApp(App):
    """The pendant on one :class:`~pendant.connection.Connection`."""

    CSS_PATH = "pendant.tcss"
    TITLE = "SR4C teach pendant"
    SCREEN_CLASSES: dict[str, type[PendantScreen]] = {
        "help": HelpScreen,
        "jog": TeachJogScreen,          # JogScreen + K: calibration
        "program": TeachProgramScreen,  # ProgramScreen + touch-up, move to point
        "run": TeachRunScreen,          # RunScreen + step back, cycle times
        "io": IOScreen,
        "alarms": AlarmsScreen,
        "drives": DrivesScreen,
        "views": ViewsScreen,
    }
    DEFAULT_MODE = "jog"
    BINDINGS = [
        # F2-F8 stay out of the footer (the help screen and the palette list them): the footer
        # keeps room for the screen's own keys and the safety keys
        *(Binding(key, f"switch_mode('{mode}')", label, priority=True, show=mode == "help") for key, mode, label in SCREEN_KEYS),
        Binding("f9", "toggle_enabling", "Enable", priority=True),
        Binding("f10", "toggle_servo", "Servo", priority=True),
        Binding("f12", "estop", "E-STOP", priority=True),
        Binding("ctrl+r", "reset", "Reset", priority=True),
        Binding("ctrl+q", "quit", "Quit", show=False, priority=True),
        Binding("ctrl+c", "quit", "Quit", show=False),   # as a terminal program ends (the editor keeps it for copy)
    ]

    snapshot: reactive[Snapshot] = reactive(Snapshot, init=False, repaint=False)
    in_control: reactive[bool] = reactive(True, init=False, repaint=False)
    enabling_held: reactive[bool] = reactive(False, init=False, repaint=False)
    robot: reactive[RobotInfo | None] = reactive(None, init=False, repaint=False)
    programs: reactive[tuple[str, ...]] = reactive((), init=False, repaint=False)
    programs_folder: reactive[str] = reactive("", init=False, repaint=False)  # "" until known
    link: reactive[str] = reactive("connected", init=False, repaint=False)  # connected | reconnecting | lost

    def __init__(self, connection: Connection, *, initial_program: str | None = None, programs_folder: str | None = None,
                 autosave: Autosave | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.connection = connection
        self.operations = Operations(self)
        self.collector = Collector()
        self.recovery = Recovery(self)
        self._session_started = False
        self.initial_program = initial_program
        self.autosave = autosave or Autosave()
        if programs_folder:
            self.set_reactive(PendantApp.programs_folder, str(Path(programs_folder).resolve()))
        self.event_log = EventLog(500)
        self.robot_error: str | None = None
        self._screens_made: dict[str, PendantScreen] = {}
        self._override_target: int | None = None
        self._shown_at = 0.0  # monotonic time the last state was shown
        self._display_timer = None
        self.alarm_walls: dict[int, float] = {}  # alarm id -> wall-clock time it was raised
        self.clock_offset: float | None = None  # wall clock minus controller time (latest state)
        self.session_id: int | None = None  # ours, once we hold control
        self._control_seen = False  # a state has shown us in control since we took it
        self.notices = Notices(self)
        self._enabling_confirmed = False  # a state has shown the switch enabled since F9 held it
        for mode in self.SCREEN_CLASSES:
            self.add_mode(mode, lambda m=mode: self.get_mode_screen(m))

    # -- start-up --------------------------------------------------------------------------
    def on_mount(self) -> None:
        self.theme = "textual-dark"
        sys.setswitchinterval(GIL_SWITCH)   # a keep-alive waiting for the GIL gets it this soon
        raise_priority()   # the UI thread too: preempted by a CPU hog while it held the GIL, it held the refresh back for 1 s
        self.connection.attach(self)
        self._start_session()
        self.call_after_refresh(self.collector.freeze)   # start-up's objects out of the collector's sight

    def on_unmount(self) -> None:
        self.collector.hold(False)

    def _start_session(self) -> None:
        self._session_started = False
        self.operations.start_session()

    def on_control_answered(self, message: ControlAnswered) -> None:
        if message.ok:
            self.session_id = message.session
            # a forced take: states still on their way may show the other session
            self._control_seen = not message.forced and self.snapshot.control == message.session
        self.in_control = message.ok
        if not message.ok:
            self.notify(phrase("view only", message.error), severity="warning", timeout=8)

    def on_robot_described(self, message: RobotDescribed) -> None:
        if message.robot is not None:
            self.robot = message.robot
            self.title = f"{message.robot.name} teach pendant"      # the arm of this cell, in the header
        else:
            self.robot_error = message.error

    def on_programs_listed(self, message: ProgramsListed) -> None:
        self.programs = message.programs
        if self._session_started:
            return
        self._session_started = True   # the first list of a session: what the start offers
        kept = [c for c in self.autosave.all() if c.program in self.programs]
        if kept:
            names = ", ".join(sorted({c.program for c in kept}))
            self.notify(f"unsaved edits kept from an earlier session: {names}; opening the program (F3, Ctrl+O) offers them back",
                        title="autosave", severity="warning", timeout=12)
        if self.initial_program:
            self.open_program(self.initial_program)
            self.initial_program = None

    def on_refused(self, message: Refused) -> None:
        self.refuse(message.what, message.error)

    def note_program_path(self, path: str) -> None:
        """A read or save reply named a program's file: its folder is the programs folder."""
        if path and not self.programs_folder:
            self.programs_folder = str(Path(path).parent)

    def programs_title(self, title: str) -> str:
        """A picker's title naming the folder it lists."""
        return f"{title} from {self.programs_folder}" if self.programs_folder else title

    def pick_program(self, title: str, then: Callable[[str | None], Any]) -> None:
        """Ask for one of the programs folder's programs (the dialog names the folder)."""
        folder = self.programs_folder or "the controller's programs folder"
        self.push_screen(PickDialog(self.programs_title(title), list(self.programs), empty=f"(no programs in {folder}: F3, then Ctrl+N makes one)"), then)

    def open_program(self, name: str) -> None:
        screen = self.get_mode_screen("program")
        assert isinstance(screen, ProgramScreen)
        screen.open(name)

    @property
    def current_program(self) -> str | None:
        """The program open in the editor, if any."""
        screen = self._screens_made.get("program")
        return screen.program_name if isinstance(screen, ProgramScreen) else None

    def teach(self, program: str, point: str) -> None:
        """Teach the current pose as ``point`` of ``program`` (through the editor, which saves
        unsaved text first and reloads the point table after)."""
        screen = self._screens_made.get("program")
        if isinstance(screen, ProgramScreen) and screen.is_mounted:
            screen.teach(program, point)
        else:
            self.operations.carry_out(TeachPoint(program, point))

    def switch_mode(self, mode: str):
        """Show another screen; a dialog open on the one left is cancelled (it would come
        back stale when the operator returns)."""
        while isinstance(self._current_screen(), ModalScreen) and len(self.screen_stack) > 1:
            self.pop_screen()
        return super().switch_mode(mode)

    def get_mode_screen(self, mode: str) -> PendantScreen:
        """The one screen of a mode, created on first use (the mode's factory returns it)."""
        if mode not in self._screens_made:
            self._screens_made[mode] = self.SCREEN_CLASSES[mode]()
            self.call_after_refresh(self.collector.freeze)   # built: its objects out of the collector's sight
        return self._screens_made[mode]

    def _current_screen(self) -> Screen | None:
        """The screen shown, or None while the app starts or closes."""
        try:
            return self.screen
        except Exception:  # ScreenStackError / UnknownModeError outside the app's run
            return None

    # -- commands: the screens' intents go to the one object that talks to the controller --
    def send(self, name: str, quiet: bool = False, **args: Any) -> None:
        """Send a command off the UI thread; show a refusal as a notification."""
        self.operations.carry_out(SendCommand(name, args, quiet=quiet))

    def on_intent(self, intent: Intent) -> None:
        """What a screen asked for (pendant.intents): the one object that talks to the
        controller carries it out."""
        self.operations.carry_out(intent)

    def refuse(self, what: str, error: str | None) -> None:
        """Show a refusal of ``what`` (a command or an action) in the pendant's words, once
        per cause (a repeating key gets the same refusal each time)."""
        text = phrase(what, error, programs_folder=self.programs_folder, connected=self.snapshot.connected)
        self.notices.show(cause_of(what, text), text, title="refused", severity="error", timeout=6)

    # -- events from the controller ---------------------------------------------------------
    def on_state_changed(self, _: StateChanged) -> None:
        """Show the newest state: at once when one of its words changed (E-stop, enabling,
        mode, program state, alarms: Snapshot.words), else at most every DISPLAY_PERIOD;
        states in between are skipped (the connection keeps only the newest), the last one
        always shows."""
        now = time.monotonic()
        wait = self._shown_at + DISPLAY_PERIOD - now
        if wait > 0 and self.connection.peek().words == self.snapshot.words:
            if self._display_timer is None:
                self._display_timer = self.set_timer(wait, self._show_latest)
            return
        self._show_latest()

    def _show_latest(self) -> None:
        self._display_timer = None
        self._shown_at = time.monotonic()
        snap = self.connection.latest()
        if not snap.connected:
            return
        self.snapshot = snap
        self.clock_offset = time.time() - snap.time
        if self._override_target is not None and round(snap.override) == self._override_target:
            self._override_target = None
        # lost control: a state after one that showed ours names another session
        if snap.control == self.session_id:
            self._control_seen = True
        elif self._control_seen and self.in_control and snap.control is not None:
            self._control_seen = False
            self.in_control = False  # another pendant took control (force): we only watch now
            self.notify("another session took control: this pendant only watches (palette: Take control)", severity="warning", timeout=8)
        self._follow_enabling(snap)
        shown = self._shown_screen()
        if shown is not None:
            shown.snapshot = snap

    def _shown_screen(self) -> PendantScreen | None:
        """The pendant screen on top, or under the dialogs on top of it: its status bar stays
        visible above a dialog and must never fall behind the controller."""
        for screen in reversed(self.screen_stack if self._current_screen() is not None else []):
            if isinstance(screen, PendantScreen):
                return screen
        return None

    def _follow_enabling(self, snap: Snapshot) -> None:
        """The enabling switch is the controller's word: when it released the switch the
        pendant held (its watchdog, control lost), the pendant lets go too, so that F9 (a
        toggle) enables again instead of releasing."""
        if snap.enabling == "enabled":
            self._enabling_confirmed = self.enabling_held
            return
        # released after the controller had it enabled since F9 (a state from before the first
        # refresh arrived is no release, however slow the link)
        if self.enabling_held and self._enabling_confirmed:
            reason = snap.enabling_reason
            self._controller_released(WATCHDOG_WORDS if reason == "watchdog" else f"the controller released the enabling switch ({reason or 'its word'})")

    def _controller_released(self, what: str) -> None:
        """The controller released the switch (``what``: the toast's words for it)."""
        self.enabling_held = False
        self.connection.enabling.set(False)
        self.notices.show("enabling", f"{what}: motion stopped; press F9 to enable it again",
                          title="enabling released", severity="warning", timeout=8)

    def on_alarm_raised(self, message: AlarmRaised) -> None:
        a = message.alarm
        axis = f" axis {a.axis}" if a.axis else ""
        self.alarm_walls[a.id] = message.wall
        notice = self.alarm_notice(a)
        if notice is not None:  # a collision, a brake that does not hold: named, with the way out
            self.notify(notice.message, title=notice.title, severity="error", timeout=ALARM_NOTICE_TIMEOUT)
        else:
            self.notify(f"{a.code}{axis}: {a.text}", title="ALARM", severity="error", timeout=8)
        self.log_event(message.wall, f"ALARM {a.code}{axis}: {a.text}", "alarm")

    def alarm_notice(self, alarm, as_raised: bool = True) -> AlarmNotice | None:
        """How the pendant announces ``alarm`` if it needs more than a reset (pendant.hints);
        ``as_raised``: it has just come, so a program shown running is interrupted by it."""
        names = tuple(j.name for j in self.robot.joints) if self.robot is not None else ()
        running = as_raised and self.snapshot.program_state in ("running", "stepping", "held", "stopping")
        return alarm_notice(alarm.code, alarm.text, alarm.axis, names, program_running=running)

    def on_log_received(self, message: LogReceived) -> None:
        self.log_event(message.wall, message.text, "log")
        if "released by its watchdog" in message.text:   # the controller's own word, never coalesced
            self._controller_released(WATCHDOG_WORDS)

    def log_event(self, wall: float, text: str, kind: str = "pendant") -> None:
        """One entry in the event log (the alarms screen shows it if it is open)."""
        self.event_log.add(wall, text, kind)
        if isinstance(self._current_screen(), AlarmsScreen):
            self.screen.show_log()

    def on_frames_received(self, _: FramesReceived) -> None:
        frames = self.connection.take_frames()   # every batch since the last notice, in one go
        if isinstance(self._current_screen(), DrivesScreen):
            self.screen.add_frames(frames, self.connection.frame_counts)

    def on_switch_dropped(self, message: SwitchDropped) -> None:
        if message.what == "enabling":
            self.enabling_held = False
        text = phrase(message.what, message.error, programs_folder=self.programs_folder, connected=self.snapshot.connected)
        cause = "enabling" if message.what == "enabling" else cause_of(message.what, text)
        self.notices.show(cause, text, title="released", severity="warning", timeout=6)

    def on_connection_lost(self, message: ConnectionLost) -> None:
        self.recovery.lost(message)
        self.snapshot = Snapshot(connected=False)
        self.enabling_held = False
        self.in_control = False
        self.session_id = None
        self.link = "reconnecting" if message.reconnecting else "lost"
        shown = self._shown_screen()
        if shown is not None:
            shown.snapshot = self.snapshot

    def on_reconnected(self, message: Reconnected) -> None:
        self.link = "connected"
        self.connection.enabling.set(False)
        self.recovery.reconnected(message)
        self._show_latest()
        if isinstance(self._current_screen(), DrivesScreen):
            self.screen.ask_frames_again()   # the new session monitors no frames yet

    async def action_quit(self) -> None:
        """Quit; unsaved edits in the editor are asked about first (save / discard / cancel)."""
        screen = self._screens_made.get("program")
        if isinstance(screen, ProgramScreen) and screen.dirty:
            screen.ask_unsaved(self.exit, "quitting")
        else:
            self.exit()

    def on_status_bar_estop_pressed(self, _: StatusBar.EstopPressed) -> None:
        self.action_estop()

    # -- actions ----------------------------------------------------------------------------
    def watch_in_control(self, value: bool) -> None:
        shown = self._shown_screen()
        if shown is not None:
            shown.in_control = value

    def watch_link(self, value: str) -> None:
        shown = self._shown_screen()
        if shown is not None:
            shown.link = value

    def action_estop(self) -> None:
        """E-stop: press the button (a latch; Ctrl+R releases it and resets)."""
        self.enabling_held = False
        self.connection.enabling.set(False)
        self.send("estop", pressed=True)
        self.notices.show("estop", "E-STOP pressed: Ctrl+R releases and resets", severity="error", timeout=5)

    def action_reset(self) -> None:
        """Release the E-stop if pressed, then reset faults and acknowledge alarms."""
        self.operations.release_and_reset(self.snapshot.estop)

    def action_toggle_enabling(self) -> None:
        """The enabling switch: toggled, because a terminal has no key-up."""
        self.enabling_held = not self.enabling_held
        self._enabling_confirmed = False
        self.connection.enabling.set(self.enabling_held)
        if self.enabling_held:
            self.notices.forget("enabling")

    def watch_enabling_held(self, held: bool) -> None:
        self.collector.hold(held)   # no full collection (a long hold of the interpreter lock) while held
        for screen in self._mode_screens():
            screen.set_class(held, "-enabling-held")

    def _mode_screens(self) -> Iterable[Screen]:
        return list(self._screens_made.values())

    def action_toggle_servo(self) -> None:
        self.send("servo_off" if self.snapshot.servo else "servo_on")

    def action_set_mode(self, mode: str) -> None:
        self.send("set_mode", mode=mode)

    def action_next_mode(self) -> None:
        current = self.snapshot.mode if self.snapshot.mode in OPERATING_MODES else "T1"
        self.action_set_mode(OPERATING_MODES[(OPERATING_MODES.index(current) + 1) % len(OPERATING_MODES)])

    def action_override(self, delta: int) -> None:
        """Override +/- delta %, counting from the last value asked for (keys repeat faster
        than the state comes back)."""
        base = self._override_target if self._override_target is not None else round(self.snapshot.override)
        percent = int(min(100, max(1, base + delta)))
        self._override_target = percent
        self.send("set_override", percent=percent)

    def action_take_control(self) -> None:
        self.operations.take_control()

    def action_inject_fault(self, axis: int, kind: str) -> None:
        self.send("inject_fault", axis=axis, kind=kind)

    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        yield from super().get_system_commands(screen)
        yield from pendant_commands(self)

    def ask_inject_fault(self, axis: int | None = None) -> None:
        """Ask which axis (unless given) and which fault, then inject it."""
        ask_inject_fault(self, axis)
