"""Messages the connection posts to the app (events up, from the controller's side)."""

from __future__ import annotations

from typing import Any

from textual.message import Message

from pendant.snapshot import Alarm


class StateChanged(Message):
    """A new ``state`` event arrived (the app fetches the latest from the connection)."""


class AlarmRaised(Message):
    def __init__(self, alarm: Alarm, wall: float) -> None:
        self.alarm = alarm
        self.wall = wall  # Unix s: the controller's ``wall`` field, else when it arrived
        super().__init__()


class LogReceived(Message):
    def __init__(self, time: float, text: str, wall: float) -> None:
        self.time = time  # controller time, s
        self.text = text
        self.wall = wall  # Unix s: the controller's ``wall`` field, else when it arrived
        super().__init__()


class FramesReceived(Message):
    def __init__(self, frames: list[dict[str, Any]]) -> None:
        self.frames = frames
        super().__init__()


class ConnectionLost(Message):
    def __init__(self, reason: str, reconnecting: bool = False) -> None:
        self.reason = reason
        self.reconnecting = reconnecting  # the connection tries again by itself
        super().__init__()


class Reconnected(Message):
    """A new session to the controller after the old one was lost (we only watch again);
    ``restarted``: the pendant started its own cabinet again to get it (what happened), else None."""

    def __init__(self, description: str, tries: int, restarted: str | None = None) -> None:
        self.description = description
        self.tries = tries
        self.restarted = restarted
        super().__init__()


class SwitchDropped(Message):
    """The enabling switch or a continuous jog was dropped because the controller refused it."""

    def __init__(self, what: str, error: str) -> None:
        self.what = what
        self.error = error
        super().__init__()


class Refused(Message):
    """The controller refused ``what`` (a command or an action); the app says so once."""

    def __init__(self, what: str, error: str | None) -> None:
        self.what = what
        self.error = error
        super().__init__()


class ProgramsListed(Message):
    def __init__(self, programs: tuple[str, ...]) -> None:
        self.programs = programs
        super().__init__()


class RobotDescribed(Message):
    """``get_robot``'s answer: the robot, or None and why not."""

    def __init__(self, robot: Any, error: str | None) -> None:
        self.robot = robot
        self.error = error
        super().__init__()


class ControlAnswered(Message):
    """``take_control``'s answer (``forced``: the operator took it from another session)."""

    def __init__(self, ok: bool, session: int | None, error: str | None, forced: bool) -> None:
        self.ok = ok
        self.session = session
        self.error = error
        self.forced = forced
        super().__init__()
