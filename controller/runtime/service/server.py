"""The socket server: one :class:`~controller.runtime.service.sessions.Session` per connection.

Wire format: :mod:`controller.runtime.wire.jsonrpc` (JSON-RPC 2.0, one object per line). Each
connection has a reader thread and a writer thread with a bounded outbox: events are encoded
once for all connections, a slow client loses old ``state`` events rather than stalling
anybody, and a client that lets its replies pile up (it sends without reading) is disconnected
with a log line. Connections are limited in number; off loopback every connection must first
authenticate with the server's token (``{"method": "authenticate", "params": {"token": ...}}``).
"""

from __future__ import annotations

import hmac
import ipaddress
import logging
import os
import socket
import threading
from collections import deque
from typing import TYPE_CHECKING

from controller.errors import ControllerError
from controller.runtime.wire import jsonrpc as wire
from controller.runtime.wire.jsonrpc import Event, Reply, WireError

if TYPE_CHECKING:
    from controller.runtime.service.cabinet import VirtualController

logger = logging.getLogger(__name__)

#: Connections served at once; one more is answered with an error and closed.
MAX_CONNECTIONS = 64
#: Events queued per connection; beyond, the oldest is dropped (a snapshot supersedes it).
MAX_QUEUED_EVENTS = 200
#: Replies queued per connection; beyond, the client is not reading: it is disconnected.
MAX_QUEUED_REPLIES = 1000


def is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


class _EncodedEvents:
    """Encode each event once, however many connections send it."""

    def __init__(self) -> None:
        self._last: tuple[int, bytes] | None = None
        self._lock = threading.Lock()

    def encode(self, event: Event) -> bytes:
        with self._lock:
            last = self._last
            if last is not None and last[0] == id(event):
                return last[1]
            data = wire.encode_event(event)
            self._last = (id(event), data)
            return data


class _Connection:
    def __init__(self, server: "ControllerServer", sock: socket.socket, address: tuple):
        self.server = server
        self.sock = sock
        self.address = address
        self.authenticated = server.token is None
        self.session = server.controller.connect()
        self._events: deque[bytes] = deque(maxlen=server.max_queued_events)
        self._replies: deque[bytes] = deque()
        self._wake = threading.Condition()
        self._closed = False
        self.session.subscribe(self._on_event)
        self.reader = threading.Thread(target=self._read, name=f"api-read-{self.session.id}", daemon=True)
        self.writer = threading.Thread(target=self._write, name=f"api-write-{self.session.id}", daemon=True)

    def start(self) -> None:
        self.writer.start()
        self.reader.start()

    def _on_event(self, event: Event) -> None:
        if not self.authenticated:
            return
        data = self.server.encoded.encode(event)
        with self._wake:
            self._events.append(data)     # a full deque drops its oldest
            self._wake.notify()

    def _send_reply(self, rid, reply: Reply) -> None:
        data = wire.encode_reply(rid, reply)
        with self._wake:
            if len(self._replies) >= self.server.max_queued_replies:
                overflow = True
            else:
                overflow = False
                self._replies.append(data)
                self._wake.notify()
        if overflow:
            logger.warning("client %s does not read its replies (%d queued): disconnected",
                           self.address, len(self._replies))
            self.server.controller.kernel_log(f"session {self.session.id} disconnected: it sent requests "
                                              f"without reading the replies")
            self.close()

    def _read(self) -> None:
        lines = wire.LineBuffer(wire.MAX_LINE)
        try:
            while not self._closed:
                try:
                    chunk = self.sock.recv(65536)
                except OSError:
                    break
                if not chunk:
                    break
                before = lines.overflowed
                for line in lines.feed(chunk):
                    self._handle(line)
                    if self._closed:
                        return
                if lines.overflowed > before:
                    self._send_reply(None, Reply.failure(f"request line longer than {wire.MAX_LINE} bytes: "
                                                         "dropped", wire.LIMIT))
        finally:
            self.close()

    def _handle(self, line: bytes) -> None:
        try:
            req = wire.parse_request(line)
        except WireError as exc:
            self._send_reply(exc.request_id, Reply.failure(str(exc), exc.code))
            return
        if req.method == "authenticate":
            token = req.params.get("token")
            if self.server.token is None or (isinstance(token, str) and
                                             hmac.compare_digest(token.encode(), self.server.token.encode())):
                self.authenticated = True
                self._send_reply(req.id, Reply.success({"session": self.session.id}))
            else:
                self._send_reply(req.id, Reply.failure("authenticate: wrong token", wire.AUTH))
            return
        if not self.authenticated:
            self._send_reply(req.id, Reply.failure("this server needs a token: send "
                                                   '{"method": "authenticate", "params": {"token": ...}} first '
                                                   "(controller serve printed where the token file is)", wire.AUTH))
            return
        self._send_reply(req.id, self.session.request(req.method, req.params))

    def _write(self) -> None:
        while True:
            with self._wake:
                while not self._replies and not self._events and not self._closed:
                    self._wake.wait()
                if self._closed and not self._replies:
                    break
                data = self._replies.popleft() if self._replies else self._events.popleft()
            try:
                self.sock.sendall(data)
            except OSError:
                break
        try:
            self.sock.close()
        except OSError:
            pass

    def close(self) -> None:
        with self._wake:
            if self._closed:
                return
            self._closed = True
            self._wake.notify()
        self.session.close()
        try:
            self.sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self.server._forget(self)


class ControllerServer:
    """Serve ``controller``'s API on ``host:port`` (port 0 picks a free one; see :attr:`port`).

    Off loopback a ``token`` is required (:class:`ControllerError` otherwise). A context
    manager; :meth:`shutdown` is idempotent and closes every connection (each closing its
    session). The controller itself is not shut down: it belongs to the caller.
    """

    def __init__(self, controller: "VirtualController", host: str = "127.0.0.1", port: int = 5020,
                 token: str | None = None, max_connections: int = MAX_CONNECTIONS,
                 max_queued_events: int = MAX_QUEUED_EVENTS, max_queued_replies: int = MAX_QUEUED_REPLIES):
        if not is_loopback(host) and not token:
            raise ControllerError(f"--host {host} is not loopback: anyone who reaches it could move the "
                                  "robot; give a token (--token or --token-file) or serve on 127.0.0.1")
        self.controller = controller
        self.token = token or None
        self.max_connections = max_connections
        self.max_queued_events = max_queued_events
        self.max_queued_replies = max_queued_replies
        self.encoded = _EncodedEvents()
        try:
            self._sock = socket.create_server((host, port), reuse_port=False)
        except OverflowError:
            raise ControllerError(f"--port {port}: use a port from 0 to 65535") from None
        except OSError as exc:
            why = (os.strerror(exc.errno) if exc.errno else str(exc)).lower()
            raise ControllerError(f"cannot listen on {host}:{port} ({why}); stop what uses that port or "
                                  "give another --port (0 picks a free one)") from None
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
            with self._lock:
                full = len(self._connections) >= self.max_connections
                closed = self._closed
            if closed:
                sock.close()
                return
            if full:
                try:
                    sock.sendall(wire.encode_reply(None, Reply.failure(
                        f"too many connections (at most {self.max_connections}): close one and retry", wire.LIMIT)))
                finally:
                    sock.close()
                continue
            conn = _Connection(self, sock, address)
            with self._lock:
                late = self._closed
                if not late:
                    self._connections.add(conn)
            if late:                       # shut down meanwhile: close it outside the lock
                conn.close()
                return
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
