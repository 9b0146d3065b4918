"""The one seam between the pendant and the controller (docs/api.md).

Everything the app sends goes through :meth:`Connection.command`; everything the controller
reports arrives on a reader thread that hands it to the app with ``post_message``. The session
is either the in-process ``VirtualController(...).connect()`` or the socket
``ControllerClient(host, port)``: both offer ``command(name, **args) -> Reply`` and
``events()``, so this module never knows which one it has.

Two switches need refreshing because a terminal has no key-up events: the enabling switch and a
continuous jog (:mod:`pendant.keepalive`).
"""

from __future__ import annotations

import logging
import math
import queue
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Protocol

import numpy as np

from pendant.keepalive import EnablingSwitch, JogRepeater, raise_reply_readers
from pendant.messages import AlarmRaised, ConnectionLost, FramesReceived, LogReceived, Reconnected, StateChanged
from pendant.snapshot import Alarm, Snapshot

log = logging.getLogger(__name__)

RECONNECT_FIRST = 0.5  # s before the first try to reconnect; doubled after each failure ...
RECONNECT_MAX = 5.0  # ... up to this
MAX_FRAMES_KEPT = 4000  # monitored frames kept for the app between two of its takes (the monitor's own depth)


def _wall(data: dict[str, Any]) -> float:
    """The event's wall-clock time (Unix s) from the controller, else the time it arrived."""
    try:
        wall = float(data.get("wall"))  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return time.time()
    return wall if math.isfinite(wall) and wall > 0 else time.time()


class Session(Protocol):
    def command(self, name: str, **args: Any) -> Any: ...
    def events(self) -> "queue.Queue[Any]": ...


#: Makes a new session after the old one was lost: (the session, what the pendant did to get
#: it, e.g. started its own cabinet again, or None).
Reconnector = Callable[[], "tuple[Session, str | None]"]


@dataclass(frozen=True)
class Result:
    """A command's reply, whatever the transport's Reply class looks like."""

    ok: bool
    error: str | None = None
    data: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def of(cls, reply: Any) -> "Result":
        if isinstance(reply, Result):
            return reply
        if isinstance(reply, dict):
            return cls(bool(reply.get("ok")), reply.get("error"), dict(reply.get("data") or {}))
        return cls(bool(getattr(reply, "ok", False)), getattr(reply, "error", None), dict(getattr(reply, "data", None) or {}))


def _unpack_event(event: Any) -> tuple[str, Any]:
    """(name, data) of an event object or of its wire dict ``{"event": ..., "data": ...}``."""
    if isinstance(event, dict):
        return str(event.get("event", "")), event.get("data")
    for attr in ("event", "name", "kind", "type"):
        name = getattr(event, attr, None)
        if isinstance(name, str):
            return name, getattr(event, "data", None)
    return "", None


class TelemetryHistory:
    """The last ``seconds`` of joints, joint velocities and TCP speed, for the plots."""

    def __init__(self, seconds: float = 20.0, rate_hz: float = 60.0) -> None:
        self.seconds = seconds
        self._rows: deque[tuple[float, tuple[float, ...], tuple[float, ...], float]] = deque(
            maxlen=int(seconds * rate_hz)
        )
        self._lock = threading.Lock()

    def add(self, snap: Snapshot) -> None:
        with self._lock:
            if self._rows and snap.time <= self._rows[-1][0]:
                if snap.time < self._rows[-1][0] - 1.0:  # controller restarted: start over
                    self._rows.clear()
                else:
                    return
            self._rows.append((snap.time, snap.joints, snap.joint_velocities, snap.tcp_speed))

    def arrays(self, seconds: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``t (N,)`` s, ``q (N, 6)`` deg, ``qd (N, 6)`` deg/s, ``v (N,)`` mm/s of the last seconds."""
        with self._lock:
            rows = list(self._rows)
        if not rows:
            return np.zeros(0), np.zeros((0, 6)), np.zeros((0, 6)), np.zeros(0)
        t = np.array([r[0] for r in rows])
        keep = t >= t[-1] - (seconds or self.seconds)
        q = np.array([r[1] for r in rows])[keep]
        qd = np.array([r[2] for r in rows])[keep]
        v = np.array([r[3] for r in rows])[keep]
        return t[keep], q, qd, v


class Connection:
    """A controller session with the pendant's threads around it.

    ``closers`` run once at :meth:`close` (e.g. shut an in-process controller down, or end the
    cabinet subprocess the pendant started).
    """

    def __init__(self, session: Session, *, description: str = "controller", closers: Iterable[Callable[[], Any]] = (),
                 reconnect: "Reconnector | None" = None) -> None:
        self.session = session
        self.description = description
        self.connected = True
        self._reconnect = reconnect  # makes a new session after the old one was lost
        self._stop = threading.Event()
        self.history = TelemetryHistory()
        self.closed = False
        self._closers = list(closers)
        self._target: Any = None
        self._latest = Snapshot()
        self._state_pending = False
        self._state_lock = threading.Lock()
        self._frames: list[dict[str, Any]] = []   # monitored frames the app has not taken yet
        self._frames_pending = False
        self.frame_counts: dict[str, Any] = {}   # the last batch's counters (seen, passed, left_out, filter)
        self._reader = threading.Thread(target=self._read_events, name="pendant-events", daemon=True)
        self.enabling = EnablingSwitch(self)
        self.jog = JogRepeater(self)

    # -- commands ---------------------------------------------------------------------------
    def command(self, name: str, **args: Any) -> Result:
        """Send one command and wait for its reply (thread-safe; never raises for a refusal)."""
        if self.closed or not self.connected:
            return Result(False, "not connected to the controller")
        try:  # both sessions are thread-safe: no lock, so a slow save never delays the enabling refresh
            return Result.of(self.session.command(name, **args))
        except Exception as exc:  # a transport failure is shown like a refusal
            log.debug("command %s failed", name, exc_info=True)  # never stderr: the UI draws there
            return Result(False, str(exc))  # the caller names the command (once)

    # -- events -----------------------------------------------------------------------------
    def attach(self, target: Any) -> None:
        """Start handing events to ``target`` (an App: anything with ``post_message``)."""
        self._target = target
        raise_reply_readers()
        first = self.command("get_state")
        if first.ok and first.data:
            self._set_state(first.data)
        self._reader.start()
        self.enabling.start()
        self.jog.start()

    def post(self, message: Any) -> None:
        if self._target is not None:
            self._target.post_message(message)

    def peek(self) -> Snapshot:
        """The newest state, leaving the :class:`StateChanged` notification as it is."""
        with self._state_lock:
            return self._latest

    def latest(self) -> Snapshot:
        """The newest state; re-arms the coalesced :class:`StateChanged` notification."""
        with self._state_lock:
            self._state_pending = False
            return self._latest

    def _set_state(self, data: dict[str, Any]) -> None:
        snap = Snapshot.from_event(data)
        self.history.add(snap)
        with self._state_lock:
            previous = self._latest
            if previous.connected and previous.time - 1.0 < snap.time < previous.time:
                return  # an older event queued behind a get_state reply: keep the newer one
            self._latest = snap
            if self._state_pending:
                return
            self._state_pending = True
        self.post(StateChanged())

    def _add_frames(self, data: Any) -> None:
        """Keep a batch of monitored frames (and its counters); one :class:`FramesReceived`
        notifies the app until it takes them (:meth:`take_frames`)."""
        frames = data if isinstance(data, list) else (data or {}).get("frames", [])
        with self._state_lock:
            self._frames.extend(frames)
            del self._frames[:-MAX_FRAMES_KEPT]
            if isinstance(data, dict):
                self.frame_counts = {k: v for k, v in data.items() if k != "frames"}
            if self._frames_pending:
                return
            self._frames_pending = True
        self.post(FramesReceived([]))

    def take_frames(self) -> list[dict[str, Any]]:
        """The frames received since the last call, oldest first (re-arms the notification)."""
        with self._state_lock:
            frames, self._frames = self._frames, []
            self._frames_pending = False
        return frames

    def _read_events(self) -> None:
        """Hand the session's events to the app; when the session ends, reconnect (if the
        connection has a ``reconnect`` factory) with a growing pause between tries."""
        while not self.closed:
            reason = self._read_session_events(self.session)
            if self.closed:
                return
            self.connected = False
            with self._state_lock:
                self._latest = Snapshot()
            if self._reconnect is None:
                self.post(ConnectionLost(reason, reconnecting=False))
                return
            self.post(ConnectionLost(reason, reconnecting=True))
            if not self._reconnect_with_backoff():
                return

    def _reconnect_with_backoff(self) -> bool:
        delay = RECONNECT_FIRST
        tries = 0
        while not self.closed:
            self._stop.wait(delay)
            if self.closed:
                return False
            tries += 1
            try:
                session, restarted = self._reconnect()  # type: ignore[misc]
            except Exception as exc:
                log.debug("reconnect %d failed: %s", tries, exc)
                delay = min(delay * 2, RECONNECT_MAX)
                continue
            old, self.session = self.session, session
            try:
                getattr(old, "close", lambda: None)()
            except Exception:
                pass
            self.connected = True
            raise_reply_readers()   # the new session's reader
            first = self.command("get_state")
            if first.ok and first.data:
                self._set_state(first.data)
            self.post(Reconnected(self.description, tries, restarted))
            return True
        return False

    def _read_session_events(self, session: Session) -> str:
        """Read one session's events until it ends; returns why it ended."""
        try:
            events = session.events()
        except Exception as exc:
            return f"cannot read events: {exc}"
        while not self.closed:
            try:
                event = events.get(timeout=0.2)
            except queue.Empty:
                if getattr(session, "closed", False):
                    break
                continue
            if event is None:
                break
            name, data = _unpack_event(event)
            try:
                if name == "state" and isinstance(data, dict):
                    self._set_state(data)
                elif name == "alarm" and isinstance(data, dict):
                    self.post(AlarmRaised(Alarm.from_dict(data), _wall(data)))
                elif name == "log" and isinstance(data, dict):
                    self.post(LogReceived(float(data.get("time", 0.0) or 0.0), str(data.get("text", "")), _wall(data)))
                elif name == "frames":
                    self._add_frames(data)
                elif name in ("closed", "disconnected"):
                    break
            except Exception:
                log.debug("bad %s event: %r", name, data, exc_info=True)
        return f"the connection to the {self.description} was lost"

    # -- life cycle -------------------------------------------------------------------------
    def close(self) -> None:
        """Release the switches, close the session and run the closers (idempotent)."""
        if self.closed:
            return
        try:
            if self.jog.active:
                self.jog.release()
            if self.enabling.held:
                self.enabling.set(False)
                self.command("enabling", state="released")
        finally:
            self.closed = True
            self._stop.set()
            for closer in [getattr(self.session, "close", None), *self._closers]:
                if closer is None:
                    continue
                try:
                    closer()
                except Exception:
                    log.debug("closing %s", self.description, exc_info=True)
