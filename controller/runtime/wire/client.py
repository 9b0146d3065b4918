"""The socket client: the same ``command``/``events``/``subscribe`` as an in-process Session.

::

    with ControllerClient("127.0.0.1", 5020) as client:
        client.command("take_control")
        reply = client.command("jog", frame="joint", axis=1, direction=1)
        event = client.events().get(timeout=1.0)     # Event(kind="state", data={...})

It speaks :mod:`controller.runtime.wire.jsonrpc` (JSON-RPC 2.0 lines); with a ``token`` it
authenticates first, as a server off loopback requires.
"""

from __future__ import annotations

import itertools
import queue
import socket
import threading
from typing import Any, Callable

from controller.errors import ConnectionLost
from controller.runtime.wire import jsonrpc as wire
from controller.runtime.wire.client_commands import ClientCommands
from controller.runtime.wire.event_inbox import EventInbox
from controller.runtime.wire.jsonrpc import AUTH, Event, Reply, WireError


class ControllerClient(ClientCommands):
    """A connection to ``controller serve``; a context manager with an idempotent :meth:`close`.

    Parameters
    ----------
    host, port : where the cabinet serves (``controller serve --host --port``).
    timeout : seconds to wait for each reply before raising :class:`ConnectionLost`.
    token : the server's token (needed off loopback).
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 5020, timeout: float = 10.0,
                 max_events: int = 2000, token: str | None = None):
        self.host, self.port, self.timeout = host, port, timeout
        try:
            self._sock = socket.create_connection((host, port), timeout=timeout)
        except (OSError, OverflowError) as exc:
            raise ConnectionLost(f"cannot connect to the controller at {host}:{port}: {exc}; "
                                 "is `controller serve` running there?") from None
        self._sock.settimeout(None)
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._ids = itertools.count(1)
        self._pending: dict[int, queue.Queue] = {}
        self._lock = threading.Lock()
        self._send_lock = threading.Lock()
        self._inbox = EventInbox(max_events)
        self._closed = False
        self.unanswered: list[Reply] = []  # replies whose id we did not send (e.g. to raw lines)
        self._reader = threading.Thread(target=self._read, name="api-client-read", daemon=True)
        self._reader.start()
        # Always at once: a server admits a connection (a session, a slot) only once it
        # authenticated, or without a token once it sent anything (see service/admission.py).
        reply = self.request("authenticate", {"token": token if token is not None else ""})
        if not reply.ok and not (token is None and reply.code == AUTH):   # no token: its commands say so
            self.close()
            what = "the token" if token is not None else "the connection"
            raise ConnectionLost(f"the controller at {host}:{port} refused {what}: {reply.error}")

    def command(self, name: str, **args: Any) -> Reply:
        return self.request(name, args)

    def request(self, name: str, args: dict) -> Reply:
        """Send one command and wait for its reply."""
        rid = next(self._ids)
        box: queue.Queue = queue.Queue(maxsize=1)
        with self._lock:
            if self._closed:
                raise ConnectionLost(f"the connection to {self.host}:{self.port} is closed")
            self._pending[rid] = box
        try:
            self.send_raw(wire.encode_request(rid, name, args))
        except ValueError as exc:   # a NaN or an object JSON cannot carry: refused before sending
            with self._lock:
                self._pending.pop(rid, None)
            return Reply.failure(f"{name}: {exc}", wire.INVALID_PARAMS)
        try:
            reply = box.get(timeout=self.timeout)
        except queue.Empty:
            with self._lock:
                self._pending.pop(rid, None)
            raise ConnectionLost(f"no reply to {name!r} from {self.host}:{self.port} within {self.timeout} s") from None
        if reply is None:
            raise ConnectionLost(f"the controller at {self.host}:{self.port} closed the connection")
        return reply

    def send_raw(self, data: bytes) -> None:
        """Send bytes as they are (tests use it for malformed lines)."""
        with self._send_lock:
            try:
                self._sock.sendall(data)
            except OSError as exc:
                raise ConnectionLost(f"sending to {self.host}:{self.port} failed: {exc}") from exc

    def events(self) -> queue.Queue:
        return self._inbox.queue

    def subscribe(self, fn: Callable[[Event], None]) -> None:
        self._inbox.subscribe(fn)

    def _read(self) -> None:
        lines = wire.LineBuffer(wire.MAX_LINE)
        try:
            while True:
                try:
                    chunk = self._sock.recv(65536)
                except OSError:
                    break
                if not chunk:
                    break
                for line in lines.feed(chunk):
                    try:
                        msg = wire.loads(line)
                    except WireError:
                        continue
                    if not isinstance(msg, dict):
                        continue
                    kind, rid, item = wire.decode_message(msg)
                    if kind == "event":
                        self._inbox.put(item)
                        continue
                    with self._lock:
                        box = self._pending.pop(rid, None) if isinstance(rid, int) else None
                        if box is None:
                            self.unanswered.append(item)
                        # the server ends the connection saying why (not admitted, a limit): every
                        # request waiting here gets that answer at once, not a time-out
                        closing = rid is None and not item.ok and item.code == wire.LIMIT
                        waiting = list(self._pending.values()) if closing else []
                        if closing:
                            self._pending.clear()
                    if box is not None:
                        box.put(item)
                    for other in waiting:
                        other.put(item)
        finally:
            with self._lock:
                self._closed = True
                pending, self._pending = self._pending, {}
            for box in pending.values():
                box.put(None)

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        with self._lock:
            self._closed = True
        try:
            self._sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        try:
            self._sock.close()
        except OSError:
            pass
        if threading.current_thread() is not self._reader:
            self._reader.join(timeout=2.0)

    def __enter__(self) -> "ControllerClient":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
