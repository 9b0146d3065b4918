"""Messages the connection posts to the app (events up, from the controller's side)."""

from __future__ import annotations

from typing import Any

from textual.message import Message

from pendant.snapshot import Alarm


class StateChanged(Message):
    """A new ``state`` event arrived (the app fetches the latest from the connection)."""


class AlarmRaised(Message):
    def __init__(self, alarm: Alarm) -> None:
        self.alarm = alarm
        super().__init__()


class LogReceived(Message):
    def __init__(self, time: float, text: str) -> None:
        self.time = time
        self.text = text
        super().__init__()


class FramesReceived(Message):
    def __init__(self, frames: list[dict[str, Any]]) -> None:
        self.frames = frames
        super().__init__()


class ConnectionLost(Message):
    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__()


class SwitchDropped(Message):
    """The enabling switch or a continuous jog was dropped because the controller refused it."""

    def __init__(self, what: str, error: str) -> None:
        self.what = what
        self.error = error
        super().__init__()
