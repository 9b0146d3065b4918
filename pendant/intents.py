"""What the operator asked for on a screen, posted up to the app as messages.

A screen never talks to the controller: it posts one of these intents (messages up) and the
app hands it to :class:`pendant.operations.Operations`, the one place that sends commands. A
reply a screen waits for comes back to it as :class:`Done` (``post_message`` from the worker
thread), tagged with what the screen asked for; a refusal is shown by the app in the pendant's
words (pendant.hints) and reaches the screen as :class:`Failed` when it asked for a reply.
"""

from __future__ import annotations

from typing import Any

from textual.message import Message
from textual.message_pump import MessagePump


class Intent(Message):
    """Something the operator asked for; ``reply_to`` (the screen) gets :class:`Done` with
    ``tag`` when the controller did it (no tag: nobody waits for the reply)."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls.handler_name = "on_intent"   # every intent goes to the app's one handler

    def __init__(self, reply_to: MessagePump | None = None, tag: str | None = None) -> None:
        self.reply_to = reply_to
        self.tag = tag
        super().__init__()


class SendCommand(Intent):
    """One controller command. ``what`` names it in a refusal (default: the command's name),
    ``done`` is shown when it worked (``str.format`` with the reply's data), ``quiet`` shows
    no refusal (a screen switching its own stream off on the way out)."""

    def __init__(self, name: str, args: dict[str, Any] | None = None, *, what: str | None = None, done: str | None = None,
                 quiet: bool = False, reply_to: MessagePump | None = None, tag: str | None = None) -> None:
        self.name = name
        self.args = dict(args or {})
        self.what = what or name
        self.done = done
        self.quiet = quiet
        super().__init__(reply_to, tag)


class RunProgram(Intent):
    """Run ``program`` (from ``from_line``, or one ``step``): whether it must be loaded first
    is decided in one place (:func:`pendant.operations.needs_load`)."""

    def __init__(self, program: str, from_line: int | None = None, step: bool = False, reply_to: MessagePump | None = None) -> None:
        self.program = program
        self.from_line = from_line
        self.step = step
        super().__init__(reply_to, "listing")


class SaveProgram(Intent):
    """Save ``text`` as ``program`` (the programs list is listed again after)."""

    def __init__(self, program: str, text: str, reply_to: MessagePump | None = None, tag: str = "saved") -> None:
        self.program = program
        self.text = text
        super().__init__(reply_to, tag)


class TeachPoint(Intent):
    """Store the current pose as ``point`` of ``program``: ``unsaved`` (the editor's text when
    it differs from the file) is saved first, a program that does not exist is made."""

    def __init__(self, program: str, point: str, unsaved: str | None = None, insert: str | None = None,
                 reply_to: MessagePump | None = None) -> None:
        self.program = program
        self.point = point
        self.unsaved = unsaved
        self.insert = insert
        super().__init__(reply_to, "taught")


class TouchUp(Intent):
    """Store the current pose into the point of the motion at ``line``/``column`` of ``program``."""

    def __init__(self, program: str, line: int, column: int, reply_to: MessagePump | None = None) -> None:
        self.program = program
        self.line = line
        self.column = column
        super().__init__(reply_to, "touched")


class Jog(Intent):
    """A (repeated) press of a continuous jog key (``args``: the jog command's), or with no
    args: stop jogging now."""

    def __init__(self, args: dict[str, Any] | None = None) -> None:
        self.args = args
        super().__init__()


class Done(Message):
    """The controller did what a screen asked for (``tag``); ``data``: its reply, ``request``:
    what was asked (the command's arguments)."""

    def __init__(self, tag: str, data: dict[str, Any], request: dict[str, Any] | None = None) -> None:
        self.tag = tag
        self.data = data
        self.request = dict(request or {})
        super().__init__()


class Failed(Message):
    """The controller refused what a screen asked for (``tag``); the app has shown why."""

    def __init__(self, tag: str, error: str) -> None:
        self.tag = tag
        self.error = error
        super().__init__()
