"""The socket server: one :class:`~controller.runtime.service.sessions.Session` per connection.

Wire format: :mod:`controller.runtime.wire.jsonrpc` (JSON-RPC 2.0, one object per line). Each
connection has a reader thread and a writer thread with a bounded outbox: events are encoded
once for all connections, a slow client loses old ``state`` events rather than stalling
anybody, and a client that lets its replies pile up (it sends without reading: its replies
exceed the reply budget, or it stays behind for a few seconds, see outbox.Stall) is
disconnected with a log line and everything it held is freed. Connections are limited in number; off loopback every connection must first
authenticate with the server's token (``{"method": "authenticate", "params": {"token": ...}}``).
What a connection may use before and after it is admitted (a pool and a deadline of its own
while pending, a request rate without control, replies by count and bytes) is
:mod:`controller.runtime.service.admission`'s.
"""

from __future__ import annotations

import hmac
import ipaddress
import logging
import os
import socket
import threading
import time
from collections import deque

from controller.errors import ControllerError
from controller.runtime.service.admission import (ADMISSION_TIMEOUT, MAX_PENDING, MAX_QUEUED_REPLY_BYTES,
                                                  OBSERVER_BURST, OBSERVER_RATE, OBSERVERS_BURST,
                                                  OBSERVERS_RATE, Admission, ReplyBudget, RequestRate)
from controller.runtime.kernel.process import URGENT_COMMANDS
from controller.runtime.service.outbox import SHARED_RESULTS, STALL_TIMEOUT, WRITE_SLICE, SharedEncodings, Sender
from controller.runtime.service.urgency import make_urgent, ordinary
from controller.runtime.wire import jsonrpc as wire
from controller.runtime.service.cabinet import VirtualController
from controller.runtime.wire.jsonrpc import Event, Reply, WireError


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


def tokens_equal(given: object, token: str) -> bool:
    """Whether ``given`` is ``token`` (timing-safe; anything not a string, or a string that is
    not valid Unicode such as a lone surrogate, is simply not the token)."""
    if not isinstance(given, str):
        return False
    return hmac.compare_digest(given.encode("utf-8", "surrogatepass"), token.encode("utf-8"))


class _Connection:
    def __init__(self, server: "ControllerServer", sock: socket.socket, address: tuple):
        self.server = server
        self.sock = sock
        self.address = address
        self.authenticated = False
        self.admitted = False      # see admission.Admission: no session until then
        self._pool: str | None = "pending"
        self.session = None
        self._deadline = time.monotonic() + server.admission_timeout
        self._rate = RequestRate(server.observer_rate, server.observer_burst)
        self._events: deque[bytes] = deque(maxlen=server.max_queued_events)
        self._replies: deque[bytes] = deque()
        self._budget = ReplyBudget(server.max_queued_replies, server.max_queued_reply_bytes)
        self._sender = Sender(sock, server.stall_timeout, lambda: (self._budget.count, self._budget.bytes))
        self._wake = threading.Condition()
        self._closed = False
        self._urgent = self._granted = False   # see _keep_urgency
        self.reader = threading.Thread(target=self._read, name=f"api-read-{address[1]}", daemon=True)
        self.writer = threading.Thread(target=self._write, name=f"api-write-{address[1]}", daemon=True)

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

    def _admit(self) -> bool:
        """Leave the pending pool for an admitted slot and a session (False: closed, no slot)."""
        with self._wake:
            if self._closed:
                return False
            ok = self.server.admission.admit(self)   # it leaves the pending pool either way
            self._pool = "admitted" if ok else None
        if not ok:
            self._send_reply(None, Reply.failure(f"too many connections (at most {self.server.max_connections}): "
                                                 "close one and retry", wire.LIMIT))
            self.close(linger=True)
            return False
        self.admitted = True
        self.authenticated = True
        self.session = self.server.controller.connect()
        self.session.subscribe(self._on_event)
        try:
            self.sock.settimeout(None)
        except OSError:
            pass
        return True

    def _send_reply(self, rid, reply: Reply, method: str | None = None) -> None:
        data = self.server.encoded.reply(rid, reply, method in SHARED_RESULTS)
        with self._wake:
            overflow = not self._budget.fits(len(data))
            if not overflow:
                self._budget.add(len(data))
                self._replies.append(data)
                self._wake.notify()
        if overflow:
            self._drop_unread(f"{self._budget.count} replies queued, {self._budget.bytes} bytes")

    def _drop_unread(self, how: str) -> None:
        """Close a connection whose client sends requests without reading the replies, saying so."""
        logger.warning("client %s does not read its replies (%s): disconnected", self.address, how)
        if self.session is not None:
            self.server.controller.kernel_log(f"session {self.session.id} disconnected: it sent requests "
                                              f"without reading the replies ({how})")
        self.close()

    def refuse(self, why: str) -> None:
        """Close a connection that is still pending, saying why (from any thread)."""
        with self._wake:
            if self._closed:
                return
            self._pool = None        # Admission already dropped it
        self._send_reply(None, Reply.failure(why, wire.LIMIT))
        self.close(linger=True)

    def _pace(self) -> None:
        """A session without control waits for its request budget (see admission.RequestRate)."""
        if self.session is None or self.server.controller.hub.control is self.session:
            return
        wait = max(self._rate.delay(), self.server.observers_rate.delay())
        if wait > 0.0:
            with self._wake:
                self._wake.wait_for(lambda: self._closed, wait)

    def _receive(self) -> bytes:
        if not self.admitted:
            left = self._deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError
            self.sock.settimeout(left)
        return self.sock.recv(65536)

    def _read(self) -> None:
        lines = wire.LineBuffer(wire.MAX_LINE)
        try:
            while not self._closed:
                try:
                    chunk = self._receive()
                except TimeoutError:
                    what = "authenticate" if self.server.token is not None else "send a request"
                    self._send_reply(None, Reply.failure(f"no request within {self.server.admission_timeout:g} s: "
                                                         f"connect when ready and {what} at once", wire.LIMIT))
                    self.close(linger=True)
                    return
                except OSError:
                    break
                if not chunk:
                    break
                before = lines.overflowed
                for line in lines.feed(chunk):
                    if not self.admitted and self.server.token is None and not self._admit():
                        return
                    self._pace()
                    if self._closed:
                        return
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
            if self.server.token is None or tokens_equal(req.params.get("token"), self.server.token):
                if not self.admitted and not self._admit():
                    return
                self._send_reply(req.id, Reply.success({"session": self.session.id}))
            else:
                self._send_reply(req.id, Reply.failure("authenticate: wrong token", wire.AUTH))
            return
        if not self.authenticated:
            self._send_reply(req.id, Reply.failure("this server needs a token: send "
                                                   '{"method": "authenticate", "params": {"token": ...}} first '
                                                   "(controller serve printed where the token file is)", wire.AUTH))
            return
        urgent = self._keep_urgency()
        if req.method in URGENT_COMMANDS:
            reply = self.session.request(req.method, req.params)
        else:
            with ordinary(urgent):
                reply = self.session.request(req.method, req.params)
        self._send_reply(req.id, reply, req.method)
        self._keep_urgency()             # (it may have taken or released control)

    def _keep_urgency(self) -> bool:
        """While this connection's session holds control, its reader runs ahead of other load
        (see urgency: its writer always does); True if it does now."""
        want = self.session is not None and self.server.controller.hub.control is self.session
        if want != self._urgent:
            self._urgent = want
            self._granted = make_urgent(None, want) and want
        return self._granted

    def _write(self) -> None:
        # Every writer runs ahead of other load (urgency): what it sends is bounded by the
        # server's own rates (events, paced replies), never by what a client sends, and a
        # writer preempted while it holds the interpreter lock would hold up the E-stop's path.
        make_urgent(None, True)
        sender = self._sender
        while True:
            with self._wake:
                while not self._replies and not self._events and not self._closed and sender.stalled is None:
                    if not sender.behind():
                        self._wake.wait(WRITE_SLICE if sender.unsent() else None)
                if sender.stalled is not None or (self._closed and not self._replies):
                    break
                reply = bool(self._replies)
                if reply:
                    data = self._replies.popleft()
                    self._budget.remove(len(data))
                else:
                    data = self._events.popleft()
            if not sender.send(data):
                break
        if sender.stalled is not None:
            self._drop_unread(sender.stalled)
        with self._wake:                 # what it held goes with it
            self._replies.clear()
            self._events.clear()
            self._budget.clear()
        try:
            self.sock.close()
        except OSError:
            pass

    def close(self, linger: bool = False) -> None:
        """Close (idempotent). ``linger``: the replies queued so far still go out (within 0.5 s),
        e.g. the error saying why the connection ends."""
        with self._wake:
            if self._closed:
                return
            self._closed = True
            self._wake.notify()
            pool, self._pool = self._pool, None
        if pool is not None:
            self.server.admission.leave(self, pool == "admitted")
        if self.session is not None:
            self.session.close()
        try:
            if linger:
                self.sock.settimeout(0.5)
            self.sock.shutdown(socket.SHUT_RD if linger else socket.SHUT_RDWR)
        except OSError:
            pass
        self.server.forget(self)


class ControllerServer:
    """Serve ``controller``'s API on ``host:port`` (port 0 picks a free one; see :attr:`port`).

    Off loopback a ``token`` is required (:class:`ControllerError` otherwise). A context
    manager; :meth:`shutdown` is idempotent and closes every connection (each closing its
    session). The controller itself is not shut down: it belongs to the caller.
    """

    def __init__(self, controller: VirtualController, host: str = "127.0.0.1", port: int = 5020,
                 token: str | None = None, max_connections: int = MAX_CONNECTIONS,
                 max_queued_events: int = MAX_QUEUED_EVENTS, max_queued_replies: int = MAX_QUEUED_REPLIES,
                 max_queued_reply_bytes: int = MAX_QUEUED_REPLY_BYTES, max_pending: int = MAX_PENDING,
                 admission_timeout: float = ADMISSION_TIMEOUT, observer_rate: float = OBSERVER_RATE,
                 observer_burst: int = OBSERVER_BURST, observers_rate: float = OBSERVERS_RATE,
                 observers_burst: int = OBSERVERS_BURST, stall_timeout: float = STALL_TIMEOUT):
        if not is_loopback(host) and not token:
            raise ControllerError(f"--host {host} is not loopback: anyone who reaches it could move the "
                                  "robot; give a token (--token or --token-file) or serve on 127.0.0.1")
        self.controller = controller
        self.token = token or None
        self.max_connections = max_connections
        self.max_queued_events = max_queued_events
        self.max_queued_replies = max_queued_replies
        self.max_queued_reply_bytes = max_queued_reply_bytes
        self.admission = Admission(max_connections, max_pending)
        self.admission_timeout = float(admission_timeout)
        self.observer_rate, self.observer_burst = float(observer_rate), int(observer_burst)
        self.observers_rate = RequestRate(observers_rate, observers_burst)
        self.stall_timeout = float(stall_timeout)
        self.encoded = SharedEncodings()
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
                closed = self._closed
            if closed:
                sock.close()
                return
            if self.admission.admitted >= self.max_connections:
                try:
                    sock.settimeout(0.5)
                    sock.sendall(wire.encode_reply(None, Reply.failure(
                        f"too many connections (at most {self.max_connections}): close one and retry", wire.LIMIT)))
                except OSError:
                    pass
                finally:
                    sock.close()
                continue
            conn = _Connection(self, sock, address)
            evicted = self.admission.arrive(conn)
            if evicted is not None:
                evicted.refuse(f"{self.admission.max_pending} newer connections wait to be admitted: "
                               "authenticate at once after connecting")
            with self._lock:
                late = self._closed
                if not late:
                    self._connections.add(conn)
            if late:                       # shut down meanwhile: close it outside the lock
                conn.close()
                return
            conn.start()

    def forget(self, conn: _Connection) -> None:
        """A connection that closed leaves the server's set (called by the connection itself)."""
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
