"""Sessions and the session hub: who is connected, who holds control, where events go.

Sessions model the pendant's cable: many observe, one holds control. The :class:`SessionHub`
fans every event out to every session (never blocking the publisher: each session's inbox is
bounded and state snapshots supersede one another) and tells its owner when the controlling
session goes away, which stops motion like unplugging a pendant.
"""

from __future__ import annotations

import itertools
import queue
import threading
from typing import Any, Callable, Protocol

from controller.errors import ControllerError, CommandError
from controller.runtime.wire.registry import CommandSpec, validate
from controller.runtime.wire.event_inbox import EventInbox
from controller.runtime.service.frame_watch import FrameWatch
from controller.runtime.wire.jsonrpc import INTERNAL_ERROR, INVALID_PARAMS, Event, Reply



class Executor(Protocol):
    """What a session runs its commands on (the cabinet): validated commands, and the last bug."""

    last_error: str | None

    def execute(self, session: "Session", spec: CommandSpec, args: dict) -> dict | None: ...

_session_ids = itertools.count(1)


class Session:
    """One client of the controller (the in-process pendant, or one socket connection).

    ``command(name, **args)`` returns a :class:`Reply`; ``events()`` is a thread-safe queue of
    :class:`Event` (the oldest are dropped when a slow reader lets it fill up);
    ``subscribe(fn)`` calls ``fn(event)`` from the controller's publishing thread instead.
    """

    def __init__(self, controller: Executor, max_events: int = 2000):
        self.id = next(_session_ids)
        self._controller = controller
        self._inbox = EventInbox(max_events)
        self.frame_watch: FrameWatch | None = None   # this session's CAN monitor, while it monitors
        self.closed = False

    @property
    def monitor_frames(self) -> bool:
        """Whether this session monitors the bus's frames."""
        return self.frame_watch is not None

    def command(self, name: str, **args: Any) -> Reply:
        """Validate and execute one command (thread-safe)."""
        return self.request(name, args)

    def request(self, name: Any, args: Any) -> Reply:
        """Like :meth:`command` with the arguments as a dict (as they come off the wire)."""
        if self.closed:
            return Reply.failure("this session is closed: connect again")
        try:
            spec, checked = validate(name, args)
        except ControllerError as exc:
            return Reply.failure(str(exc), INVALID_PARAMS)
        try:
            return Reply.success(self._controller.execute(self, spec, checked) or {})
        except ControllerError as exc:
            return Reply.failure(str(exc))
        except Exception as exc:   # a bug must not take the session (or the cabinet) down: say it
            self._controller.last_error = f"{name}: {exc!r}"
            return Reply.failure(f"{name} failed inside the controller: {exc!r}; this is a bug, "
                                 "please report it with the command and its arguments", INTERNAL_ERROR)

    def events(self) -> queue.Queue:
        return self._inbox.queue

    def subscribe(self, fn: Callable[[Event], None]) -> None:
        self._inbox.subscribe(fn)

    def deliver(self, event: Event) -> None:
        """Called by the hub for each event (never blocks). The bus's frames go to this session's
        monitor, which sends its newest frames with the next state event (the state rate)."""
        watch = self.frame_watch
        if event.kind == "frames":
            if watch is not None:
                watch.take(event.data)
            return
        if event.kind == "state" and watch is not None:
            batch = watch.batch()
            if batch is not None:
                self._inbox.put(Event("frames", batch))
        self._inbox.put(event)

    def close(self) -> None:
        """Disconnect (idempotent): if this session held control, motion stops."""
        if not self.closed:
            self.closed = True
            self._controller.hub.remove(self)

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class SessionHub:
    """The connected sessions, the controlling one, and the fan-out of events.

    Parameters
    ----------
    on_control_lost : called with a reason when the controlling session disconnects, releases
        control or has it taken over (the cabinet stops motion then).
    on_monitors_changed : called with whether any session now monitors CAN frames.
    on_watched_changed : called with whether any session is connected, when that changes.
    """

    def __init__(self, on_control_lost: Callable[[str], None], on_monitors_changed: Callable[[bool], None],
                 on_watched_changed: Callable[[bool], None] = lambda watched: None):
        self._on_watched_changed = on_watched_changed
        self._watched = False
        self._watch_lock = threading.Lock()   # the changes are told in order, the last one true
        self._lock = threading.RLock()
        self.sessions: list[Session] = []
        self.control: Session | None = None
        self._on_control_lost = on_control_lost
        self._on_monitors_changed = on_monitors_changed
        self.last_error: str | None = None

    def add(self, session: Session) -> bool:
        """Add ``session``; True if it is the one that ended a time with no session."""
        with self._lock:
            self.sessions.append(session)
        return self._watched_may_change()

    def remove(self, session: Session) -> None:
        with self._lock:
            if session in self.sessions:
                self.sessions.remove(session)
            lost = self.control is session
            if lost:
                self.control = None
        self._watched_may_change()
        if session.frame_watch is not None:
            session.frame_watch = None
            self._monitors_changed()
        if lost:
            self._on_control_lost(f"the controlling session {session.id} disconnected")

    def _watched_may_change(self) -> bool:
        """Tell whether any session is connected, when that changed (the kernel publishes
        its state slowly while nobody watches); True if it changed to watched."""
        with self._watch_lock:
            watched = bool(self.sessions)
            if watched == self._watched:
                return False
            self._watched = watched
            self._on_watched_changed(watched)
            return watched

    @property
    def control_id(self) -> int | None:
        c = self.control
        return c.id if c is not None else None

    def require_control(self, session: Session, command: str) -> None:
        c = self.control
        if c is not session:
            holder = f"session {c.id} holds it" if c is not None else "nobody holds it"
            raise CommandError(f"{command} needs control ({holder}): send take_control first")

    def take(self, session: Session, force: bool) -> None:
        with self._lock:
            previous = self.control
            if previous is not None and previous is not session:
                if not force:
                    raise CommandError(f"take_control: session {previous.id} holds control; "
                                       "send force=true to take it over")
                self.control = None
            self.control = session
        if previous is not None and previous is not session:
            self._on_control_lost(f"session {session.id} took control from session {previous.id}")

    def release(self, session: Session) -> None:
        with self._lock:
            if self.control is not session:
                raise CommandError("release_control: this session does not hold control")
            self.control = None
        self._on_control_lost(f"session {session.id} released control")

    def set_monitor(self, session: Session, on: bool, text: str = "", rows: int = 50) -> None:
        """Start, change or stop ``session``'s CAN monitor: the same filter again keeps its
        counters (a resized screen), another one starts them at zero; a filter that does not
        parse is refused (CommandError) and the monitor stays as it was."""
        watch = session.frame_watch
        if not on:
            session.frame_watch = None
        elif watch is not None and watch.text == text:
            watch.resized(rows)
        else:
            session.frame_watch = FrameWatch(text, rows)
        self._monitors_changed()

    def _monitors_changed(self) -> None:
        with self._lock:
            want = any(s.monitor_frames for s in self.sessions)
        self._on_monitors_changed(want)

    def publish(self, event: Event) -> None:
        """Deliver ``event`` to every session (a broken subscriber never stops the others)."""
        with self._lock:
            sessions = list(self.sessions)
        for s in sessions:
            try:
                s.deliver(event)
            except Exception as exc:
                self.last_error = f"event subscriber of session {s.id} failed: {exc!r}"

    def close_all(self) -> None:
        with self._lock:
            sessions = list(self.sessions)
        for s in sessions:
            s.closed = True
