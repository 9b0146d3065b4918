"""The loopback socket server: one :class:`~controller.runtime.api.Session` per connection.

Wire format (docs/api.md): newline-delimited JSON in UTF-8. A request is
``{"id": 7, "cmd": "jog", "args": {...}}``; its reply carries the same ``id``; events have no id.
A line that is not JSON, not an object or has no ``cmd`` is answered with ``ok: false`` (and the
``id`` when one could be read) and changes nothing. A closed connection closes its session, which
stops motion if it held control. Each connection has a writer thread with a bounded queue, so a
slow client loses old ``state`` events rather than stalling the cabinet; replies are never dropped.
"""

from __future__ import annotations

import json
import queue
import socket
import threading
from typing import TYPE_CHECKING, Any

from controller.runtime.api import Event, Reply

if TYPE_CHECKING:
    from controller.runtime.controller import VirtualController

MAX_LINE = 4 * 1024 * 1024  # a saved program travels in one line


def encode(message: dict) -> bytes:
    return (json.dumps(message, separators=(",", ":"), allow_nan=False) + "\n").encode("utf-8")


def parse_request(line: bytes) -> tuple[Any, Any, Any, str | None]:
    """``(id, cmd, args, error)`` of one request line; ``error`` says what is wrong with it."""
    try:
        text = line.decode("utf-8")
    except UnicodeDecodeError as exc:
        return None, None, None, f"request is not UTF-8 (byte {exc.start}): send UTF-8 JSON, one object per line"
    try:
        msg = json.loads(text)
    except json.JSONDecodeError as exc:
        return None, None, None, (f"malformed JSON at line {exc.lineno} column {exc.colno}: {exc.msg}; "
                                  'send one object per line like {"id": 1, "cmd": "get_state", "args": {}}')
    if not isinstance(msg, dict):
        return None, None, None, f"a request must be a JSON object, got {type(msg).__name__}"
    rid = msg.get("id")
    if "cmd" not in msg:
        return rid, None, None, "request has no 'cmd': add the command name, e.g. \"cmd\": \"get_state\""
    extra = sorted(set(msg) - {"id", "cmd", "args"})
    if extra:
        return rid, None, None, f"unknown request field(s) {', '.join(map(repr, extra))}: use id, cmd, args"
    return rid, msg["cmd"], msg.get("args", {}), None


class _Connection:
    def __init__(self, server: "ControllerServer", sock: socket.socket, address: tuple):
        self.server = server
        self.sock = sock
        self.address = address
        self.session = server.controller.connect()
        self.outbox: queue.Queue[bytes | None] = queue.Queue()
        self.pending_events = 0
        self._lock = threading.Lock()
        self.session.subscribe(self._on_event)
        self.reader = threading.Thread(target=self._read, name=f"api-read-{self.session.id}", daemon=True)
        self.writer = threading.Thread(target=self._write, name=f"api-write-{self.session.id}", daemon=True)

    def start(self) -> None:
        self.writer.start()
        self.reader.start()

    def _on_event(self, event: Event) -> None:
        with self._lock:
            if self.pending_events >= self.server.max_queued_events:
                return  # this client is slow: drop the event, the next snapshot supersedes it
            self.pending_events += 1
        self.outbox.put(b"E" + encode(event.to_wire()))

    def _send_reply(self, rid: Any, reply: Reply) -> None:
        self.outbox.put(b"R" + encode(reply.to_wire(rid)))

    def _read(self) -> None:
        buf = b""
        try:
            while True:
                try:
                    chunk = self.sock.recv(65536)
                except OSError:
                    break
                if not chunk:
                    break
                buf += chunk
                while b"\n" in buf:
                    line, buf = buf.split(b"\n", 1)
                    if line.strip():
                        self._handle(line)
                if len(buf) > MAX_LINE:
                    self._send_reply(None, Reply.failure(f"request line longer than {MAX_LINE} bytes: dropped"))
                    buf = b""
        finally:
            self.close()

    def _handle(self, line: bytes) -> None:
        rid, cmd, args, error = parse_request(line)
        if error is not None:
            self._send_reply(rid, Reply.failure(error))
            return
        self._send_reply(rid, self.session.request(cmd, args))

    def _write(self) -> None:
        while True:
            item = self.outbox.get()
            if item is None:
                break
            if item[:1] == b"E":
                with self._lock:
                    self.pending_events -= 1
            try:
                self.sock.sendall(item[1:])
            except OSError:
                break
        try:
            self.sock.close()
        except OSError:
            pass

    def close(self) -> None:
        self.session.close()
        self.outbox.put(None)
        try:
            self.sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self.server._forget(self)


class ControllerServer:
    """Serve ``controller``'s API on ``host:port`` (port 0 picks a free one; see :attr:`port`).

    A context manager; :meth:`shutdown` is idempotent and closes every connection (each closing
    its session). The controller itself is not shut down: it belongs to the caller.
    """

    def __init__(self, controller: "VirtualController", host: str = "127.0.0.1", port: int = 5020,
                 max_queued_events: int = 200):
        self.controller = controller
        self.max_queued_events = max_queued_events
        self._sock = socket.create_server((host, port), reuse_port=False)
        self.host, self.port = self._sock.getsockname()[:2]
        self._connections: set[_Connection] = set()
        self._lock = threading.Lock()
        self._closed = False
        self._acceptor = threading.Thread(target=self._accept, name="api-accept", daemon=True)
        self._acceptor.start()

    def _accept(self) -> None:
        while True:
            try:
                sock, address = self._sock.accept()
            except OSError:
                return
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            conn = _Connection(self, sock, address)
            with self._lock:
                if self._closed:
                    conn.close()
                    return
                self._connections.add(conn)
            conn.start()

    def _forget(self, conn: _Connection) -> None:
        with self._lock:
            self._connections.discard(conn)

    @property
    def connections(self) -> int:
        with self._lock:
            return len(self._connections)

    def serve_forever(self) -> None:
        """Block until :meth:`shutdown` is called (from a signal handler or another thread)."""
        self._acceptor.join()

    def shutdown(self) -> None:
        with self._lock:
            if self._closed:
                return
            self._closed = True
            conns = list(self._connections)
        try:
            self._sock.close()
        except OSError:
            pass
        for conn in conns:
            conn.close()

    def __enter__(self) -> "ControllerServer":
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()
