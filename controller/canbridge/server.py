"""A socketcand server for a python-can bus: masters in other processes reach it over TCP.

```python
import can
from controller.canbridge import SocketcandServer
with can.Bus(interface="virtual", channel="drives") as bus, \\
        SocketcandServer(bus, channel="drives", port=29536) as server:
    ...   # elsewhere: can.Bus(interface="socketcand", host="127.0.0.1", port=29536, channel="drives")
```

Each client gets a RAW-mode session (:mod:`controller.canbridge.session`): every frame on the
bus is forwarded to it, and the frames it sends go onto the bus and to the other clients (as
socketcand's raw sockets see each other's frames). Two threads: ``canbridge-io`` accepts,
reads and writes the sockets (non-blocking, one selector), ``canbridge-bus`` receives from the
bus and hands each frame to every client at once; a client too slow to take its frames is
dropped, never waited for. The server listens on loopback unless told otherwise.

Timestamps: frames from the bus keep their own (the emulated drives stamp with the wall clock,
``time.time()``, or with simulated bus time from 0 in lockstep) where socketcand's
``seconds.useconds`` carries them (:func:`~controller.canbridge.protocol.wire_time`), else they
get the bridge's clock; frames from a client, which socketcand's ``send`` gives no time, are
stamped with ``clock()`` (default ``time.time``: the emulated drives' bus time when they run on
the wall clock) as they are put on the bus.
"""

from __future__ import annotations

import logging
import selectors
import socket
import threading
import time
from dataclasses import dataclass

import can

from controller.canbridge import protocol
from controller.canbridge.limits import Limits, check_host
from controller.canbridge.session import NO_BUS, RAW, Session
from controller.errors import BusConfigError

logger = logging.getLogger(__name__)

#: The bus thread notices a shutdown within this [s].
BUS_POLL = 0.05
#: Frames taken off the bus at once and sent to each client as one write.
BATCH = 64
#: How long a frame from a client may wait for room in the bus's transmit queue [s].
SEND_TIMEOUT = 0.01
_LISTEN, _WAKE = object(), object()


@dataclass(frozen=True)
class BridgeStatistics:
    """Counters since the server started."""

    clients: int              # connected now
    accepted: int             # connections served
    refused: int              # connections over max_clients
    dropped: int              # clients dropped for lagging (or a socket error)
    bus_frames: int           # frames taken off the bus
    frames_to_clients: int    # bus frames forwarded (once each, whatever the number of clients)
    frames_from_clients: int  # frames clients put on the bus
    errors: int               # elements answered < error ... >
    not_carried: int          # bus frames socketcand's classic CAN cannot carry (CAN FD)


class SocketcandServer:
    """Serves ``bus`` to socketcand clients (python-can's ``socketcand`` interface, Kayak...).

    Parameters
    ----------
    bus : can.BusABC
        The bus served. It must not receive its own frames (python-can's default): frames from
        one client reach the others through the bridge itself.
    channel : str
        The bus name clients open (``< open NAME >``, python-can's ``channel=``), 1-16 characters.
    host, port :
        Where to listen: loopback (``127.0.0.1`` or ``::1``) unless ``allow_remote``; port 0
        picks a free one (:attr:`port` tells which).
    limits : Limits
        Clients, element length, per-client rate, backlog.
    clock : callable () -> float
        Bus time [s] for the frames clients send (default ``time.time``).
    own_bus : bool
        Shut ``bus`` down with the server.
    """

    def __init__(self, bus: can.BusABC, channel: str = "can0", host: str = "127.0.0.1", port: int = 0, *,
                 limits: Limits | None = None, allow_remote: bool = False, clock=time.time,
                 own_bus: bool = False):
        self.bus = bus
        self.channel = protocol.check_bus_name(channel)
        self.limits = limits if limits is not None else Limits()
        if not isinstance(self.limits, Limits):
            raise BusConfigError(f"limits {limits!r}: give a controller.canbridge.Limits")
        if not callable(clock):
            raise BusConfigError(f"clock {clock!r}: give a function returning bus time [s], e.g. time.time")
        self.clock = clock
        self._own_bus = own_bus
        host = check_host(host, allow_remote)
        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise BusConfigError(f"port {port!r}: a TCP port 0..65535 (0: any free one)")
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        listener = socket.socket(family, socket.SOCK_STREAM)
        try:
            listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            listener.bind((host, port))
            listener.listen(self.limits.max_clients + 4)
            listener.setblocking(False)
        except OSError as exc:
            listener.close()
            raise BusConfigError(f"cannot listen on {host} port {port}: {exc.strerror or exc}; "
                                 "choose another port (or 0 for any free one)") from exc
        self._listener = listener
        self._address = listener.getsockname()[:2]
        self._lock = threading.Lock()
        self._closed = False
        self._stop = threading.Event()
        self._sessions: tuple[Session, ...] = ()      # replaced, never changed in place
        self._counts = dict(accepted=0, refused=0, dropped=0, bus_frames=0, frames_to_clients=0,
                            frames_from_clients=0, not_carried=0, closed_errors=0)
        self.failure: BaseException | None = None     # what stopped the bus thread, if anything
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._wake_w.setblocking(False)
        self._wake_pending = False
        self._selector = selectors.DefaultSelector()
        self._selector.register(listener, selectors.EVENT_READ, _LISTEN)
        self._selector.register(self._wake_r, selectors.EVENT_READ, _WAKE)
        self._io = threading.Thread(target=self._serve, name=f"canbridge-io-{self.port}", daemon=True)
        self._pump = threading.Thread(target=self._pump_bus, name=f"canbridge-bus-{self.port}", daemon=True)
        self._io.start()
        self._pump.start()

    # --- what it serves ---------------------------------------------------------------------

    @property
    def address(self) -> tuple[str, int]:
        """(host, port) it listens on (or listened on, once shut down)."""
        return self._address

    @property
    def port(self) -> int:
        return self.address[1]

    @property
    def url(self) -> str:
        """``can://host:port`` as socketcand's beacon gives it."""
        host, port = self.address
        return f"can://[{host}]:{port}" if ":" in host else f"can://{host}:{port}"

    def bus_options(self) -> dict:
        """The keywords of python-can's client: ``can.Bus(**server.bus_options())``."""
        host, port = self.address
        return {"interface": "socketcand", "host": host, "port": port, "channel": self.channel}

    def statistics(self) -> BridgeStatistics:
        sessions = self._sessions
        c = self._counts
        errors = c["closed_errors"] + sum(s.errors for s in sessions)
        return BridgeStatistics(len(sessions), c["accepted"], c["refused"], c["dropped"], c["bus_frames"],
                                c["frames_to_clients"], c["frames_from_clients"], errors, c["not_carried"])

    # --- the bus thread ---------------------------------------------------------------------

    def _pump_bus(self) -> None:
        recv, clock, counts = self.bus.recv, self.clock, self._counts
        try:
            while not self._stop.is_set():
                msg = recv(BUS_POLL)
                if msg is None:
                    continue
                counts["bus_frames"] += 1
                sessions = self._sessions
                if not any(session.mode == RAW for session in sessions):
                    continue           # nobody to forward to: no formatting either
                elements, taken = [], 0
                while msg is not None:
                    element = protocol.format_frame(msg, protocol.wire_time(msg.timestamp, clock()))
                    if element is None:
                        counts["not_carried"] += 1
                    else:
                        elements.append(element)
                    taken += 1
                    msg = recv(0.0) if taken < BATCH else None
                    counts["bus_frames"] += msg is not None
                counts["frames_to_clients"] += len(elements)
                if elements:
                    data = b"".join(elements)
                    for session in sessions:
                        session.forward(data)
        except Exception as exc:   # the bus failed (shut down under us, interface gone)
            if not self._stop.is_set():
                self.failure = exc
                logger.error("socketcand bridge: the bus failed, clients are closed: %s", exc)
                self._stop.set()
                self._wake()

    # --- the socket thread ------------------------------------------------------------------

    def _wake(self, session: Session | None = None) -> None:
        """Have the socket thread look at the sessions (from any thread; cheap when repeated)."""
        if not self._wake_pending:
            self._wake_pending = True
            try:
                self._wake_w.send(b"\0")
            except OSError:
                pass

    def _serve(self) -> None:
        selector = self._selector
        try:
            while not self._stop.is_set():
                for key, mask in selector.select(self._tend()):
                    what = key.data
                    if what is _LISTEN:
                        self._accept()
                    elif what is _WAKE:
                        try:
                            while self._wake_r.recv(4096):
                                pass
                        except (BlockingIOError, InterruptedError):
                            pass
                        self._wake_pending = False
                    else:
                        if mask & selectors.EVENT_READ:
                            self._read(what)
                        if mask & selectors.EVENT_WRITE:
                            what.flush()
        except Exception as exc:   # a bug here must not leave clients hanging on a dead server
            logger.exception("socketcand bridge: socket thread failed")
            self.failure = exc
            self._stop.set()
        finally:
            for session in self._sessions:
                self._drop(session, count=False)

    def _accept(self) -> None:
        limits = self.limits
        while True:
            try:
                sock, peer = self._listener.accept()
            except (BlockingIOError, InterruptedError):
                return
            except OSError as exc:   # out of file descriptors...: the next select tries again
                logger.warning("socketcand bridge: accept failed: %s", exc)
                return
            sock.setblocking(False)
            if len(self._sessions) >= limits.max_clients:
                try:
                    sock.send(protocol.error_element(f"too many clients ({limits.max_clients}): try again later"))
                except OSError:
                    pass
                sock.close()
                self._counts["refused"] += 1
                continue
            try:
                sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, limits.send_buffer)
            except OSError:
                pass
            session = Session(sock, peer, self.channel, limits, self.clock, self._wake)
            self._sessions = self._sessions + (session,)
            self._counts["accepted"] += 1
            self._selector.register(sock, selectors.EVENT_READ, session)
            session.events = selectors.EVENT_READ
            session.write(protocol.HI)

    def _read(self, session: Session) -> None:
        if session.pending or session.closing:
            return
        try:
            data = session.sock.recv(16384)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:
            data = b""
        if not data:
            self._drop(session, count=False)
            return
        if hasattr(socket, "TCP_QUICKACK"):   # as socketcand: a client's Nagle waits on our ACK
            try:
                session.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_QUICKACK, 1)
            except OSError:
                pass
        session.pending.extend(session.reader.feed(data))
        self._handle_pending(session)

    def _handle_pending(self, session: Session) -> None:
        now = time.monotonic()
        while session.pending and not session.closing and not session.closed:
            if not session.take_token(now):
                return
            msg = session.handle(session.pending.popleft())
            if msg is not None:
                self._transmit(msg, session)

    def _transmit(self, msg: can.Message, origin: Session) -> None:
        try:
            self.bus.send(msg, timeout=SEND_TIMEOUT)
        except (can.CanError, ValueError) as exc:
            origin.errors += 1
            origin.write(protocol.error_element(f"send failed: {exc}"))
            return
        self._counts["frames_from_clients"] += 1
        element = protocol.format_frame(msg, protocol.wire_time(msg.timestamp, self.clock()))
        for other in self._sessions:
            if other is not origin and other.mode == RAW:
                other.forward(element)

    def _tend(self) -> float | None:
        """Drop lagging and finished sessions, resume throttled ones, set what each waits for;
        returns the select time-out [s] (None: until something happens)."""
        due = None
        now = time.monotonic()
        for session in self._sessions:
            if session.pending and not session.closing:
                self._handle_pending(session)
            if session.closed or session.lagging:
                self._drop(session, count=session.lagging and not session.closed)
                continue
            if session.mode == NO_BUS and not session.closing:
                if now >= session.open_by:
                    session.closing = True
                    session.write(protocol.error_element(
                        f"bus {self.channel!r} not opened within {self.limits.open_within:g} s"))
                else:
                    due = session.open_by if due is None else min(due, session.open_by)
            backlog = session.wants_write()
            if session.closing and not backlog:
                self._drop(session, count=False)
                continue
            events = 0 if session.pending or session.closing else selectors.EVENT_READ
            if backlog:
                if now < session.hold_until:
                    due = session.hold_until if due is None else min(due, session.hold_until)
                else:
                    events |= selectors.EVENT_WRITE
            if session.pending and not session.closing:
                when = session.token_due()
                due = when if due is None else min(due, when)
            if events != session.events:     # (0: out of the selector, waiting for a timer)
                if not session.events:
                    self._selector.register(session.sock, events, session)
                elif not events:
                    self._selector.unregister(session.sock)
                else:
                    self._selector.modify(session.sock, events, session)
                session.events = events
        return None if due is None else max(0.0, due - now)

    def _drop(self, session: Session, count: bool = True) -> None:
        if session not in self._sessions:
            return
        self._sessions = tuple(s for s in self._sessions if s is not session)
        self._counts["closed_errors"] += session.errors
        if count:
            self._counts["dropped"] += 1
            logger.warning("socketcand bridge: client %s dropped: %d bytes waited for it (it stopped "
                           "reading, or its connection failed)", session.peer, len(session.backlog))
        if session.events:
            try:
                self._selector.unregister(session.sock)
            except (KeyError, ValueError, OSError):
                pass
            session.events = 0
        session.close()

    # --- life cycle -------------------------------------------------------------------------

    def shutdown(self) -> None:
        """Close every client and stop listening (idempotent); the bus too if ``own_bus``."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
        self._stop.set()
        self._wake()
        for thread in (self._io, self._pump):
            if thread is not threading.current_thread():
                thread.join(timeout=2.0)
        for session in self._sessions:
            session.close()
        self._selector.close()
        for sock in (self._listener, self._wake_r, self._wake_w):
            sock.close()
        if self._own_bus:
            self.bus.shutdown()

    def __enter__(self) -> "SocketcandServer":
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown()
