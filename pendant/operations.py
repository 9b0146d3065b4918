"""The one place that talks to the controller for the pendant's screens.

The screens post intents (:mod:`pendant.intents`); the app hands each to :class:`Operations`,
which sends the commands on a worker thread (a command may wait for a slow save, and the UI
must never wait) and hands every result over with ``post_message``: to the app (refusals, the
programs list, the robot, control) or to the screen that asked (:class:`~pendant.intents.Done`).
Work of several commands lives here and nowhere else: what "run X from line N" needs
(:func:`run_plan`), teaching a point into a program that may not exist yet, touch-up and the
re-read after it, the session's start and the return after a reconnect.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

from pendant.connection import Result
from pendant.intents import Done, Failed, Intent, Jog, RunProgram, SaveProgram, SendCommand, TeachPoint, TouchUp
from pendant.messages import ControlAnswered, ProgramsListed, Refused, RobotDescribed
from pendant.snapshot import RobotInfo, Snapshot

if TYPE_CHECKING:
    from pendant.app import PendantApp

#: Program states in which the controller's program goes on: run and step act on it as it is.
ACTIVE_PROGRAM_STATES = ("running", "held", "stepping", "stopping")


def new_program_text(name: str) -> str:
    """The text of a new, empty program ``name``."""
    return f"; {name}.prg\nPROGRAM {name}\nEND\n\nPOINTS\n"


@dataclass(frozen=True)
class RunPlan:
    """What running a program takes: ``load`` it first or not, then ``command`` with ``args``."""

    load: bool
    command: str
    args: dict[str, Any]


def run_plan(snap: Snapshot, program: str, from_line: int | None, step: bool, file_text: str | None,
             loaded_text: str | None) -> RunPlan:
    """Whether ``program`` must be loaded before it runs (from ``from_line``) or steps.

    The controller's program goes on as it is while it is active (a step or continue from a
    hold; a second run is the controller's to refuse). Otherwise the file is loaded again unless
    the controller has this very program ready and the file (``file_text``) is what it loaded
    (``loaded_text``, the load reply's text): an edit saved since, a program loaded by someone
    else, a finished run all load again, so what runs is always the file as it is now.
    """
    command, args = ("step", {}) if step else ("run", {"from_line": from_line})
    if snap.program_state in ACTIVE_PROGRAM_STATES or snap.state == "held":
        return RunPlan(False, command, args)
    fresh = (snap.program == program and snap.program_state == "ready" and file_text is not None
             and file_text == loaded_text)
    return RunPlan(not fresh, command, args)


class Operations:
    """Carries out the screens' intents on the app's connection (see the module docstring)."""

    def __init__(self, app: "PendantApp") -> None:
        self.app = app
        self.connection = app.connection
        self._loaded: dict[str, str] = {}   # program -> the text the controller loaded (load reply)

    # -- plumbing ---------------------------------------------------------------------------
    def _worker(self, work: Callable[[], Any], group: str = "commands") -> None:
        self.app.run_worker(work, thread=True, group=group)

    def _command(self, name: str, **args: Any) -> Result:
        result = self.connection.command(name, **args)
        if result.ok and name == "load_program":
            self._loaded[str(args.get("program"))] = str(result.data.get("text", ""))
        return result

    @staticmethod
    def _reply(intent: Intent, data: dict[str, Any], request: dict[str, Any] | None = None) -> None:
        if intent.reply_to is not None and intent.tag is not None:
            intent.reply_to.post_message(Done(intent.tag, data, request or {}))

    def _refuse(self, intent: Intent | None, what: str, error: str | None, quiet: bool = False) -> None:
        if not quiet:
            self.app.post_message(Refused(what, error))
        if intent is not None and intent.reply_to is not None and intent.tag is not None:
            intent.reply_to.post_message(Failed(intent.tag, error or "refused"))

    def _notify(self, text: str, **kwargs: Any) -> None:
        self.app.notify(text, **kwargs)   # thread-safe: it posts a message

    # -- intents ----------------------------------------------------------------------------
    def carry_out(self, intent: Intent) -> None:
        """Start the work ``intent`` asks for (never blocks the UI)."""
        if isinstance(intent, Jog):
            if intent.args is not None:
                self.connection.jog.press(**intent.args)   # non-blocking: the repeater thread sends
            else:
                self._worker(self.connection.jog.release, "jog")
            return
        work = {SendCommand: self._send, RunProgram: self._run, SaveProgram: self._save, TeachPoint: self._teach,
                TouchUp: self._touch_up}[type(intent)]
        self._worker(lambda: work(intent), "program" if not isinstance(intent, SendCommand) else "commands")

    def _send(self, intent: SendCommand) -> None:
        result = self._command(intent.name, **intent.args)
        if not result.ok:
            self._refuse(intent, intent.what, result.error, intent.quiet)
            return
        if intent.done:
            try:
                text = intent.done.format(**result.data)
            except (KeyError, ValueError, IndexError, TypeError):   # a reply without the field: the words alone
                text = intent.done.split("{")[0].rstrip(" (")
            self._notify(text, timeout=3)
        self._reply(intent, result.data, intent.args)

    def _run(self, intent: RunProgram) -> None:
        name = intent.program
        read = self._command("read_program", program=name)
        plan = run_plan(self.app.snapshot, name, intent.from_line, intent.step,
                        read.data.get("text") if read.ok else None, self._loaded.get(name))
        text = read.data.get("text", "") if read.ok else None
        if plan.load:
            loaded = self._command("load_program", program=name)
            if not loaded.ok:
                self._refuse(None, f"load {name}", loaded.error)
                return
            text = loaded.data.get("text", text)
        if text is not None:
            self._reply(intent, {"text": text}, {"program": name})
        ran = self._command(plan.command, **plan.args)
        if not ran.ok:
            self._refuse(None, plan.command, ran.error)

    def _save(self, intent: SaveProgram) -> None:
        saved = self._command("save_program", program=intent.program, text=intent.text)
        if not saved.ok:
            self._refuse(intent, f"save {intent.program}", saved.error)
            return
        self._reply(intent, saved.data, {"program": intent.program, "text": intent.text})
        self.list_programs()

    def _teach(self, intent: TeachPoint) -> None:
        program, point = intent.program, intent.point
        if intent.unsaved is not None:
            saved = self._command("save_program", program=program, text=intent.unsaved)
            if not saved.ok:
                self._refuse(intent, f"save {program}", saved.error)
                return
        elif program not in self.app.programs:
            made = self._command("save_program", program=program, text=new_program_text(program))
            if not made.ok:
                self._refuse(intent, f"new {program}", made.error)
                return
            self.list_programs()
        taught = self._command("teach", program=program, point=point)
        if not taught.ok:
            self._refuse(intent, f"teach {point}", taught.error)
            return
        self._notify(f"taught {point} in {program}", timeout=2)
        if intent.reply_to is not None:
            read = self._command("read_program", program=program)
            if read.ok:
                self._reply(intent, {"text": read.data.get("text", "")}, {"program": program, "point": point, "insert": intent.insert})

    def _touch_up(self, intent: TouchUp) -> None:
        target = {"program": intent.program, "line": intent.line, "column": intent.column}
        done = self._command("touch_up", **target)
        if not done.ok:
            self._refuse(intent, "touch-up", done.error)
            return
        read = self._command("read_program", program=intent.program)
        if read.ok:
            self._reply(intent, {"text": read.data.get("text", "")}, target)
        self._notify(f"touched up {done.data.get('point')} (line {intent.line})", timeout=3)

    # -- the session ------------------------------------------------------------------------
    def start_session(self) -> None:
        """Take control, describe the robot, list the programs (on a worker thread)."""
        self._worker(self._start_session, "session")

    def _start_session(self) -> None:
        control = self._command("take_control")
        self.app.post_message(ControlAnswered(control.ok, control.data.get("session"), control.error, forced=False))
        self._describe_robot()
        self.list_programs()

    def after_reconnect(self, take_control: bool = False) -> None:
        """Describe the robot and list the programs again on a new session (and take control
        on one the pendant may own: a cabinet it started again itself)."""
        self._worker(self._start_session if take_control else self._after_reconnect, "session")

    def _after_reconnect(self) -> None:
        self._describe_robot()
        self.list_programs()

    def _describe_robot(self) -> None:
        robot = self._command("get_robot")
        self.app.post_message(RobotDescribed(RobotInfo.from_reply(robot.data) if robot.ok else None, robot.error))

    def list_programs(self) -> None:
        """List the programs folder (on the calling worker thread)."""
        listed = self._command("list_programs")
        if listed.ok:
            self.app.post_message(ProgramsListed(tuple(listed.data.get("programs", ()))))

    def take_control(self) -> None:
        def take() -> None:
            control = self._command("take_control", force=True)
            if control.ok:
                self.app.post_message(ControlAnswered(True, control.data.get("session"), None, forced=True))
            else:
                self._refuse(None, "take_control", control.error)
        self._worker(take)

    def release_and_reset(self, estop: bool) -> None:
        """Ctrl+R: release the E-stop if it is pressed, then reset faults and alarms."""
        def reset() -> None:
            if estop:
                released = self._command("estop", pressed=False)
                if not released.ok:
                    self._refuse(None, "estop", released.error)
                    return
            result = self._command("reset")
            if not result.ok:
                self._refuse(None, "reset", result.error)
        self._worker(reset)
