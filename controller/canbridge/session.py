"""One client of the socketcand bridge: its protocol state, its send budget and its backlog.

A session starts in socketcand's NO_BUS mode (greeted ``< hi >``, it may only ``< open NAME >``
the served bus), goes to BCM mode on ``< ok >`` (it may ``send``, ``sendrtr``, ``echo``; the
broadcast manager's cyclic jobs and filters are not served) and to RAW mode on ``< rawmode >``
(every frame on the bus is forwarded to it; ``< bcmmode >`` stops that). Each element costs one
token of a bucket refilled at ``frames_per_s`` up to ``burst``: a client that sends faster is
simply not read until it has tokens again (TCP holds it back; nothing it sent is lost).

Output goes out through :meth:`Session.write`, from the server's thread and from the bus
thread: it sends at once what the socket takes (non-blocking) and keeps the rest; a backlog
over ``backlog_bytes`` marks the client as lagging, and the server drops it, so that a client
that stops reading never holds up the bus or the other clients.
"""

from __future__ import annotations

import socket
import threading
import time
from collections import deque

import can

from controller.canbridge import protocol
from controller.canbridge.limits import Limits
from controller.errors import BridgeError

NO_BUS, BCM, RAW = "NO_BUS", "BCM", "RAW"
#: After ``< ok >`` to ``< rawmode >`` frames are held this long, or until the client sends its
#: next element [s]: python-can's client reads that answer with one ``recv`` and compares it
#: whole, so a frame in the same read would fail its handshake.
HANDSHAKE_GRACE = 0.05
#: socketcand's broadcast-manager commands, which this bridge does not serve (RAW mode only).
BCM_JOBS = frozenset({"add", "update", "delete", "filter", "muxfilter", "subscribe", "unsubscribe"})


class Session:
    """A connected client: socket, protocol mode, pending elements, token bucket, backlog."""

    def __init__(self, sock: socket.socket, peer, bus_name: str, limits: Limits, clock, on_backlog):
        self.sock = sock
        self.peer = peer
        self.bus_name = bus_name
        self.limits = limits
        self.clock = clock                      # bus time for the frames it sends [s]
        self.on_backlog = on_backlog            # (session) -> None: output waits, or lagging
        self.mode = NO_BUS
        self.reader = protocol.ElementReader(limits.max_element)
        self.pending: deque = deque()           # elements read, not yet handled
        self.tokens = float(limits.burst)
        self.refilled = time.monotonic()
        self.hold_until = 0.0                   # monotonic time before which frames wait [s]
        self.open_by = self.refilled + limits.open_within   # ... by which it must open the bus [s]
        self.lock = threading.RLock()
        self.backlog = bytearray()
        self.lagging = False                    # backlog over the limit: to be dropped
        self.closing = False                    # answered, then to be closed
        self.closed = False
        self.errors = 0
        self.events = 0                         # what the server's selector waits for on it

    # --- input ------------------------------------------------------------------------------

    def take_token(self, now: float) -> bool:
        """One element's worth of budget, if there is one (refilled since the last call)."""
        limits = self.limits
        self.tokens = min(float(limits.burst), self.tokens + (now - self.refilled) * limits.frames_per_s)
        self.refilled = now
        if self.tokens >= 1.0 - 1e-9:        # (a whole token, give or take the float rounding)
            self.tokens = max(0.0, self.tokens - 1.0)
            return True
        return False

    def token_due(self) -> float:
        """Monotonic time at which the next token is there [s]."""
        return self.refilled + (1.0 - self.tokens) / self.limits.frames_per_s

    def handle(self, element) -> can.Message | None:
        """Carry out one element (or the reader's complaint about one): answer it and return
        the frame it puts on the bus, if any."""
        if self.hold_until:      # it sends again, so it has read its handshake: frames may go
            self.hold_until = 0.0
        try:
            if isinstance(element, BridgeError):
                raise element
            verb, args = protocol.split_element(element)
            return self._command(verb, args)
        except BridgeError as exc:
            self.errors += 1
            self.write(protocol.error_element(str(exc)))
            return None

    def _command(self, verb: str, args: list[str]) -> can.Message | None:
        if verb == "echo" and not args:
            self.write(protocol.ECHO)
            return None
        if self.mode == NO_BUS:
            if verb != "open":
                raise BridgeError(f"unknown command {verb!r}: first < open {self.bus_name} >")
            if args != [self.bus_name]:
                self.closing = True
                raise BridgeError(f"could not open bus {' '.join(args)!r}: this server serves "
                                  f"{self.bus_name!r}")
            self.mode = BCM
            self.write(protocol.OK)
            return None
        if verb == "send":
            return protocol.parse_send(args, self.clock())
        if verb == "sendrtr":
            return protocol.parse_sendrtr(args, self.clock())
        if verb in ("rawmode", "bcmmode") and not args:
            with self.lock:      # the mode, then the answer: frames forwarded after it follow it
                if verb == "rawmode" and self.mode != RAW:
                    self.hold_until = time.monotonic() + HANDSHAKE_GRACE
                self.mode = RAW if verb == "rawmode" else BCM
                self.write(protocol.OK)
            return None
        if verb == "open":
            raise BridgeError(f"bus {self.bus_name!r} is open already")
        if verb in BCM_JOBS:
            raise BridgeError(f"{verb}: broadcast-manager jobs are not served; use < rawmode >")
        if verb in ("controlmode", "isotpmode", "fdsend"):
            raise BridgeError(f"{verb} is not served (classic CAN frames in RAW mode only)")
        raise BridgeError(f"unknown command {verb!r}")

    # --- output -----------------------------------------------------------------------------

    def write(self, data: bytes, frames: bool = False) -> bool:
        """Send ``data`` now as far as the socket takes it, keep the rest (``frames`` also
        while the handshake hold lasts); False once the backlog is over the limit (the client
        is lagging and gets dropped)."""
        with self.lock:
            if self.closed or self.lagging:
                return False
            if not self.backlog and (not frames or time.monotonic() >= self.hold_until):
                try:
                    sent = self.sock.send(data)
                except (BlockingIOError, InterruptedError):
                    sent = 0
                except OSError:
                    sent = -1                    # reset by the peer: the server closes it
                if sent == len(data):
                    return True
                if sent > 0:
                    data = data[sent:]
                self.lagging = sent < 0
            if not self.lagging:
                self.backlog += data
                self.lagging = len(self.backlog) > self.limits.backlog_bytes
            ok = not self.lagging
        self.on_backlog(self)
        return ok

    def forward(self, data: bytes) -> bool:
        """Bus frames for a client in RAW mode (others ignore them); as :meth:`write`."""
        with self.lock:
            if self.mode != RAW:
                return True
            return self.write(data, frames=True)

    def flush(self) -> bool:
        """Send what the backlog holds (the socket is writable); True when it is empty."""
        with self.lock:
            if self.closed or self.lagging or time.monotonic() < self.hold_until:
                return not self.backlog
            while self.backlog:
                try:
                    sent = self.sock.send(self.backlog)
                except (BlockingIOError, InterruptedError):
                    return False
                except OSError:
                    self.lagging = True
                    return False
                del self.backlog[:sent]
            return True

    def wants_write(self) -> bool:
        with self.lock:
            return bool(self.backlog) and not self.lagging and not self.closed

    def close(self) -> None:
        """Close the socket (idempotent)."""
        with self.lock:
            if self.closed:
                return
            self.closed = True
            self.backlog.clear()
        try:
            self.sock.close()
        except OSError:
            pass
