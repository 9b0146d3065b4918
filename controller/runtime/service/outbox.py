"""A connection's sending side: bytes out without blocking for long, a stall deadline, and what
all connections share (each event, and each published result, encoded once).

Observers are paced by not reading their socket (admission.RequestRate), so a client that
floods requests and never reads gets its replies at its request rate: it never reaches the
reply budget, and the kernel's buffers (megabytes on loopback) swallow minutes of them. Without
a deadline it would hold its slot, its threads and those buffers for ever. Here the writer never
blocks for more than :data:`WRITE_SLICE`, counts what the client has actually taken (the bytes
handed to the kernel less those the kernel still holds for it) and closes a connection that has
been *behind* for :data:`STALL_TIMEOUT` (see :class:`Stall`); everything it held is freed then.
"""

from __future__ import annotations

import select
import socket
import sys
import time
import threading
from typing import Callable

from controller.runtime.wire import jsonrpc as wire
from controller.runtime.wire.jsonrpc import Event, Reply

try:                                   # POSIX; elsewhere unsent_bytes says it cannot tell
    import fcntl
    import termios
except ImportError:                    # pragma: no cover
    fcntl = termios = None

#: Commands whose result is a copy the cabinet publishes (the same object until the next
#: publication, never changed): encoded once for every observer asking until then.
SHARED_RESULTS = frozenset({"get_state", "get_statistics"})
#: Seconds the writer waits for its socket at a time (then it checks whether it is behind).
WRITE_SLICE = 0.2
#: Seconds a connection may stay behind (see :class:`Stall`) before it is closed: far longer than
#: any reading client pauses (a client reads in a thread of its own), short enough that a client
#: that never reads holds its slot and buffers only briefly.
STALL_TIMEOUT = 3.0
#: Bytes of replies queued here above which a connection counts as behind even while its client
#: still takes a little (a client reading a byte now and then).
REPLY_HIGH_WATER = 4 * 1024 * 1024


class Stall:
    """Whether a connection has been *behind* for longer than ``timeout`` seconds.

    Behind: something waits to reach the client (a reply queued or being sent, or bytes still in
    the socket's kernel queue) and either the client took none of it since the last
    :meth:`check` or more than ``high_water`` bytes of replies are queued here. The kernel's own
    buffers are counted too (a loopback socket's grow to megabytes, holding minutes of paced
    replies a client never reads). Only the writer thread calls :meth:`check` (after each send
    attempt and each bounded wait); ``clock`` is injectable for tests.
    """

    def __init__(self, timeout: float = STALL_TIMEOUT, high_water: int = REPLY_HIGH_WATER, clock=time.monotonic):
        self.timeout, self.high_water = float(timeout), int(high_water)
        self._clock = clock
        self._since: float | None = None
        self._taken = -1

    def check(self, waiting: bool, taken: int, queued_bytes: int) -> float | None:
        """Record one step of the writer. ``taken``: bytes the client has taken so far (any
        count that grows when it reads); returns how long the connection has been behind [s]
        once that exceeds the timeout (the caller closes it), else None."""
        progressed, self._taken = taken != self._taken, taken
        if not waiting or (progressed and queued_bytes <= self.high_water):
            self._since = None
            return None
        now = self._clock()
        if self._since is None:
            self._since = now
            return None
        behind = now - self._since
        return behind if behind > self.timeout else None


def unsent_bytes(sock: socket.socket) -> int | None:
    """Bytes the kernel still holds for ``sock``'s peer (sent, not yet taken: Linux TIOCOUTQ), or
    None where the system cannot tell."""
    if fcntl is None:
        return None
    try:
        raw = fcntl.ioctl(sock.fileno(), termios.TIOCOUTQ, b"\0\0\0\0")
    except (OSError, ValueError, AttributeError):
        return None
    return int.from_bytes(raw, sys.byteorder, signed=True)


class Sender:
    """Send one connection's bytes (:meth:`send`) and keep its stall clock (:meth:`behind`).

    ``queued()`` says how many replies, and how many bytes of them, wait in the connection's
    own queue (read without a lock: a glance, not a transaction). Only the writer thread uses it.
    """

    def __init__(self, sock: socket.socket, timeout: float, queued: Callable[[], tuple[int, int]]):
        self.sock = sock
        self._queued = queued
        self._stall = Stall(timeout)
        self._handed = 0                # bytes handed to the kernel so far
        self._writable = select.poll()
        self._writable.register(sock, select.POLLOUT)
        self.stalled: str | None = None  # why it must close, once it must

    def unsent(self) -> int:
        """Bytes handed to the kernel that the client has not taken yet (0 where unknown)."""
        return unsent_bytes(self.sock) or 0

    def behind(self, left: int = 0) -> bool:
        """One step of the stall clock with ``left`` bytes of the current item still to send;
        True (and :attr:`stalled` says why) once this connection must close."""
        unsent = unsent_bytes(self.sock)
        count, size = self._queued()
        late = self._stall.check(bool(left) or bool(count) or bool(unsent), self._handed - (unsent or 0), size)
        if late is None:
            return False
        self.stalled = (f"it took nothing for {late:.1f} s; {count} more replies and "
                        f"{size + left + (unsent or 0)} bytes waiting")
        return True

    def send(self, data: bytes) -> bool:
        """Send ``data``, waiting for the socket in slices; False when the connection ends (it
        failed, or it stalled: see :attr:`stalled`)."""
        view = memoryview(data)
        while True:
            try:
                sent = self.sock.send(view, socket.MSG_DONTWAIT)
            except BlockingIOError:
                sent = 0
            except OSError:
                return False
            self._handed += sent
            view = view[sent:]
            if view and not sent:
                self._writable.poll(WRITE_SLICE * 1000.0)
            if self.behind(len(view)):
                return False
            if not view:
                return True


class SharedEncodings:
    """Encode each event once, however many connections send it, and each shared result (the
    published snapshot and statistics, the same object until the next publication) once,
    however many observers ask for it."""

    def __init__(self) -> None:
        self._event: tuple[object, bytes] | None = None
        self._results: list[tuple[object, bytes]] = []     # the latest first
        self._lock = threading.Lock()

    def encode(self, event: Event) -> bytes:
        with self._lock:
            last = self._event
            if last is not None and last[0] is event:
                return last[1]
            data = wire.encode_event(event)
            self._event = (event, data)
            return data

    def reply(self, rid, reply: Reply, shared: bool = False) -> bytes:
        """``wire.encode_reply(rid, reply)``; a ``shared`` result (see SHARED_RESULTS) seen
        lately is not encoded again."""
        data = reply.data
        if not (shared and reply.ok and isinstance(data, dict)):
            return wire.encode_reply(rid, reply)
        with self._lock:
            for obj, result in self._results:
                if obj is data:
                    break
            else:
                result = wire.encode_result(data)
                self._results = [(data, result)] + self._results[:len(SHARED_RESULTS) - 1]
        return wire.encode_reply_with(rid, result)
