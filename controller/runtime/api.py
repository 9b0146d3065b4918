"""The command/event API (docs/api.md): command table, validation, replies, events, sessions.

Every command is checked here against :data:`COMMANDS` before the controller sees it: unknown
commands, unknown or missing arguments, wrong types and out-of-range values are answered with
``ok: false`` and an error naming the command, the argument and what is allowed, and change
nothing. Sessions model the pendant's cable: many observe, one holds control.
"""

from __future__ import annotations

import itertools
import queue
import threading
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

from controller.errors import CommandError, ControllerError

if TYPE_CHECKING:
    from controller.runtime.controller import VirtualController


@dataclass(frozen=True)
class Reply:
    """The answer to one command: ``ok`` and ``data``, or ``ok: false`` and an ``error`` text."""

    ok: bool
    data: dict = field(default_factory=dict)
    error: str | None = None

    @staticmethod
    def success(data: dict | None = None) -> "Reply":
        return Reply(True, data or {}, None)

    @staticmethod
    def failure(error: str) -> "Reply":
        return Reply(False, {}, error)

    def to_wire(self, request_id: Any) -> dict:
        if self.ok:
            return {"id": request_id, "ok": True, "data": self.data}
        return {"id": request_id, "ok": False, "error": self.error}


@dataclass(frozen=True)
class Event:
    """Something the controller tells every session: ``kind`` is state, alarm, log or frames."""

    kind: str
    data: Any

    def to_wire(self) -> dict:
        return {"event": self.kind, "data": self.data}


# --- argument specifications ---------------------------------------------------------------

_MISSING = object()


@dataclass(frozen=True)
class Arg:
    """One command argument: its type, default (``_MISSING`` = required) and allowed values."""

    kind: type | tuple[type, ...]
    default: Any = _MISSING
    choices: tuple | None = None
    low: float | None = None
    high: float | None = None
    nullable: bool = False

    def check(self, cmd: str, name: str, value: Any) -> Any:
        if value is None and self.nullable:
            return None
        kinds = self.kind if isinstance(self.kind, tuple) else (self.kind,)
        ok = isinstance(value, kinds) and not (isinstance(value, bool) and bool not in kinds)
        if not ok and float in kinds and isinstance(value, int) and not isinstance(value, bool):
            value, ok = float(value), True
        if not ok:
            want = " or ".join(k.__name__ for k in kinds) + (" or null" if self.nullable else "")
            raise CommandError(f"{cmd}: argument '{name}' must be {want}, got {value!r}")
        if self.choices is not None and value not in self.choices:
            allowed = ", ".join(repr(c) for c in self.choices)
            raise CommandError(f"{cmd}: argument '{name}' must be one of {allowed}, got {value!r}")
        if self.low is not None and value < self.low or self.high is not None and value > self.high:
            raise CommandError(f"{cmd}: argument '{name}' must be within {self.low:g}..{self.high:g}, got {value!r}")
        return value


@dataclass(frozen=True)
class CommandSpec:
    """A command: whether it needs control, its arguments, an optional cross-argument check."""

    needs_control: bool
    args: dict[str, Arg] = field(default_factory=dict)
    check: Callable[[dict], None] | None = None


CARTESIAN_AXES = ("x", "y", "z", "rx", "ry", "rz")


def _check_jog(a: dict) -> None:
    if a["frame"] == "joint":
        if isinstance(a["axis"], bool) or not isinstance(a["axis"], int) or not 1 <= a["axis"] <= 6:
            raise CommandError(f"jog: frame 'joint' needs axis 1..6, got {a['axis']!r}")
    elif a["axis"] not in CARTESIAN_AXES:
        raise CommandError(f"jog: frame {a['frame']!r} needs axis one of {', '.join(CARTESIAN_AXES)}, "
                           f"got {a['axis']!r}")
    if a["direction"] not in (1, -1):
        raise CommandError(f"jog: argument 'direction' must be +1 or -1, got {a['direction']!r}")
    if a["mode"] == "incremental" and a["step"] is None:
        raise CommandError("jog: mode 'incremental' needs 'step' (0.01..10 mm or deg)")


def _check_program_or_text(a: dict) -> None:
    if (a["program"] is None) == (a["text"] is None):
        raise CommandError("check_program: give exactly one of 'program' (a name) or 'text'")


_PROGRAM = Arg(str)
COMMANDS: dict[str, CommandSpec] = {
    "take_control": CommandSpec(False, {"force": Arg(bool, False)}),
    "release_control": CommandSpec(False, {"force": Arg(bool, False)}),
    "get_state": CommandSpec(False),
    "get_robot": CommandSpec(False),
    "list_programs": CommandSpec(False),
    "read_program": CommandSpec(False, {"program": _PROGRAM}),
    "check_program": CommandSpec(False, {"program": Arg(str, None, nullable=True),
                                         "text": Arg(str, None, nullable=True)}, _check_program_or_text),
    "monitor_frames": CommandSpec(False, {"on": Arg(bool)}),
    "servo_on": CommandSpec(True),
    "servo_off": CommandSpec(True),
    "set_mode": CommandSpec(True, {"mode": Arg(str, choices=("T1", "T2", "AUTO"))}),
    "enabling": CommandSpec(True, {"state": Arg(str, choices=("released", "enabled", "panic"))}),
    "jog": CommandSpec(True, {
        "frame": Arg(str, choices=("joint", "world", "tool")),
        "axis": Arg((int, str)),
        "direction": Arg(int),
        "mode": Arg(str, "continuous", choices=("continuous", "incremental")),
        "step": Arg(float, None, low=0.01, high=10.0, nullable=True),
        "speed": Arg(float, 100.0, low=1.0, high=100.0),
    }, _check_jog),
    "jog_stop": CommandSpec(True),
    "teach": CommandSpec(True, {"program": _PROGRAM, "point": Arg(str)}),
    "save_program": CommandSpec(True, {"program": _PROGRAM, "text": Arg(str)}),
    "load_program": CommandSpec(True, {"program": _PROGRAM}),
    "run": CommandSpec(True, {"from_line": Arg(int, None, low=1, high=1e9, nullable=True)}),
    "step": CommandSpec(True),
    "hold": CommandSpec(True),
    "continue": CommandSpec(True),
    "stop": CommandSpec(True),
    "set_override": CommandSpec(True, {"percent": Arg(float, low=1.0, high=100.0)}),
    "estop": CommandSpec(True, {"pressed": Arg(bool)}),
    "reset": CommandSpec(True),
    "ack_alarm": CommandSpec(True, {"id": Arg(int)}),
    "set_input": CommandSpec(True, {"index": Arg(int, low=1, high=16), "value": Arg(bool)}),
    "inject_fault": CommandSpec(True, {
        "axis": Arg(int, low=1, high=6),
        "kind": Arg(str, choices=("following_error", "encoder", "overcurrent", "silence", "heartbeat")),
    }),
}


def validate(cmd: Any, args: Any) -> tuple[CommandSpec, dict]:
    """Check a command against :data:`COMMANDS`; returns its spec and the arguments with defaults."""
    if not isinstance(cmd, str) or not cmd:
        raise CommandError(f"'cmd' must be a command name (a string), got {cmd!r}")
    spec = COMMANDS.get(cmd)
    if spec is None:
        known = ", ".join(sorted(COMMANDS))
        raise CommandError(f"unknown command {cmd!r}; known commands: {known}")
    if args is None:
        args = {}
    if not isinstance(args, dict):
        raise CommandError(f"{cmd}: 'args' must be an object, got {type(args).__name__}")
    unknown = sorted(set(args) - set(spec.args))
    if unknown:
        expected = ", ".join(spec.args) or "none"
        raise CommandError(f"{cmd}: unknown argument(s) {', '.join(map(repr, unknown))} (expected: {expected})")
    out = {}
    for name, arg in spec.args.items():
        if name in args:
            out[name] = arg.check(cmd, name, args[name])
        elif arg.default is _MISSING:
            raise CommandError(f"{cmd}: missing argument '{name}'")
        else:
            out[name] = arg.default
    if spec.check is not None:
        spec.check(out)
    return spec, out


# --- sessions -------------------------------------------------------------------------------

_session_ids = itertools.count(1)


class EventInbox:
    """Where one client's events go: to its subscribers if it has any, else to a bounded queue.

    The queue never blocks the publisher: when a slow reader lets it fill up, the oldest event
    is dropped to make room (state snapshots supersede one another).
    """

    def __init__(self, max_events: int = 2000):
        self.queue: queue.Queue[Event] = queue.Queue(maxsize=max_events)
        self._subscribers: list[Callable[[Event], None]] = []
        self._lock = threading.Lock()

    def subscribe(self, fn: Callable[[Event], None]) -> None:
        with self._lock:
            self._subscribers.append(fn)

    def put(self, event: Event) -> None:
        with self._lock:
            subscribers = list(self._subscribers)
        if subscribers:
            for fn in subscribers:
                fn(event)
            return
        while True:
            try:
                self.queue.put_nowait(event)
                return
            except queue.Full:
                try:
                    self.queue.get_nowait()
                except queue.Empty:
                    pass


class Session:
    """One client of the controller (the in-process pendant, or one socket connection).

    ``command(name, **args)`` returns a :class:`Reply`; ``events()`` is a thread-safe queue of
    :class:`Event` (the oldest are dropped when a slow reader lets it fill up);
    ``subscribe(fn)`` calls ``fn(event)`` from the controller's publishing thread instead.
    """

    def __init__(self, controller: "VirtualController", max_events: int = 2000):
        self.id = next(_session_ids)
        self._controller = controller
        self._inbox = EventInbox(max_events)
        self.monitor_frames = False
        self.closed = False

    def command(self, name: str, **args: Any) -> Reply:
        """Validate and execute one command (thread-safe)."""
        return self.request(name, args)

    def request(self, name: Any, args: Any) -> Reply:
        """Like :meth:`command` with the arguments as a dict (as they come off the wire)."""
        if self.closed:
            return Reply.failure("this session is closed: connect again")
        try:
            spec, checked = validate(name, args)
            return Reply.success(self._controller._execute(self, name, spec, checked) or {})
        except ControllerError as exc:
            return Reply.failure(str(exc))
        except Exception as exc:   # a bug must not take the session (or the cabinet) down: say it
            self._controller.last_error = f"{name}: {exc!r}"
            return Reply.failure(f"{name} failed inside the controller: {exc!r}; this is a bug, "
                                 "please report it with the command and its arguments")

    def events(self) -> queue.Queue:
        return self._inbox.queue

    def subscribe(self, fn: Callable[[Event], None]) -> None:
        self._inbox.subscribe(fn)

    def deliver(self, event: Event) -> None:
        """Called by the controller for each event (never blocks)."""
        if event.kind == "frames" and not self.monitor_frames:
            return
        self._inbox.put(event)

    def close(self) -> None:
        """Disconnect (idempotent): if this session held control, motion stops."""
        if not self.closed:
            self.closed = True
            self._controller._session_closed(self)

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
