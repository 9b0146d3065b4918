"""The socket client: the same ``command``/``events``/``subscribe`` as an in-process Session.

::

    with ControllerClient("127.0.0.1", 5020) as client:
        client.command("take_control")
        reply = client.command("jog", frame="joint", axis=1, direction=1)
        event = client.events().get(timeout=1.0)     # Event(kind="state", data={...})
"""

from __future__ import annotations

import itertools
import json
import queue
import socket
import threading
from typing import Any, Callable

from controller.errors import ConnectionLost
from controller.runtime.api import Event, EventInbox, Reply
from controller.runtime.server import encode


class ControllerClient:
    """A connection to ``controller serve``; a context manager with an idempotent :meth:`close`.

    Parameters
    ----------
    host, port : where the cabinet serves (``controller serve --host --port``).
    timeout : seconds to wait for each reply before raising :class:`ConnectionLost`.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 5020, timeout: float = 10.0,
                 max_events: int = 2000):
        self.host, self.port, self.timeout = host, port, timeout
        try:
            self._sock = socket.create_connection((host, port), timeout=timeout)
        except OSError as exc:
            raise ConnectionLost(f"cannot connect to the controller at {host}:{port}: {exc}; "
                                 "is `controller serve` running there?") from exc
        self._sock.settimeout(None)
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._ids = itertools.count(1)
        self._pending: dict[int, queue.Queue] = {}
        self._lock = threading.Lock()
        self._send_lock = threading.Lock()
        self._inbox = EventInbox(max_events)
        self._closed = False
        self.unanswered: list[dict] = []  # replies whose id we did not send (e.g. to raw lines)
        self._reader = threading.Thread(target=self._read, name="api-client-read", daemon=True)
        self._reader.start()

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
        self.send_raw(encode({"id": rid, "cmd": name, "args": args}))
        try:
            msg = box.get(timeout=self.timeout)
        except queue.Empty:
            with self._lock:
                self._pending.pop(rid, None)
            raise ConnectionLost(f"no reply to {name!r} from {self.host}:{self.port} within {self.timeout} s")
        if msg is None:
            raise ConnectionLost(f"the controller at {self.host}:{self.port} closed the connection")
        return Reply(bool(msg.get("ok")), msg.get("data") or {}, msg.get("error"))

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
        f = self._sock.makefile("rb")
        try:
            for line in f:
                try:
                    msg = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if "event" in msg:
                    self._inbox.put(Event(msg["event"], msg.get("data")))
                    continue
                with self._lock:
                    box = self._pending.pop(msg.get("id"), None) if isinstance(msg.get("id"), int) else None
                    if box is None:
                        self.unanswered.append(msg)
                if box is not None:
                    box.put(msg)
        except (OSError, ValueError):
            pass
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
        self._reader.join(timeout=2.0)

    def __enter__(self) -> "ControllerClient":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
