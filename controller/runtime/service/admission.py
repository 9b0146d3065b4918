"""What a socket connection may use of the cabinet: admission, request rate and queued replies.

The server (:mod:`controller.runtime.service.server`) asks these three small objects before it
spends anything on a connection, so that no client, authenticated or not, can keep another out
or make the cyclic task wait:

- :class:`Admission`: a connection is *pending* until it is admitted (it authenticated, or on a
  server without a token it sent its first request). Pending connections have a pool of their
  own (:data:`MAX_PENDING`) and a deadline (:data:`ADMISSION_TIMEOUT`): idle sockets can never
  use up the slots of admitted ones (:data:`~controller.runtime.service.server.MAX_CONNECTIONS`).
- :class:`RequestRate`: a token bucket per connection, and one shared by all. A session without
  control may send :data:`OBSERVER_RATE` requests per second (bursts of :data:`OBSERVER_BURST`),
  all of them together :data:`OBSERVERS_RATE`; beyond, a reader stops reading until the buckets
  refill, so TCP flow control slows the sender and the flood costs the cabinet nothing. The
  controlling session is never slowed.
- :class:`ReplyBudget`: replies queued per connection, counted and in bytes
  (:data:`MAX_QUEUED_REPLY_BYTES`); a client that sends requests without reading their replies
  is disconnected before it can grow the server.
- a stall deadline (:mod:`controller.runtime.service.outbox`): a connection whose client takes
  nothing of what is sent to it for a few seconds is closed, however slowly it is paced.
"""

from __future__ import annotations

import threading
import time

#: Connections waiting to be admitted (no token yet, or no request yet), at most; one more
#: pushes out the one waiting longest.
MAX_PENDING = 16
#: Seconds a connection may stay pending; then it is answered with an error and closed.
ADMISSION_TIMEOUT = 2.0
#: Requests per second a session without control may send (sustained) ...
OBSERVER_RATE = 20.0
#: ... and in one burst.
OBSERVER_BURST = 40
#: Requests per second all sessions without control may send together (and in one burst): however
#: many connections flood, the service process spends a bounded share on them.
OBSERVERS_RATE = 200.0
OBSERVERS_BURST = 200
#: Bytes of replies queued per connection before it counts as not reading (one reply is always
#: queued, however large: the largest, a 1 MB program's text, JSON-escaped, fits anyway).
MAX_QUEUED_REPLY_BYTES = 16 * 1024 * 1024


class Admission:
    """Two pools of connections: pending (at most ``max_pending``: a new one pushes out the one
    waiting longest, so a flood of idle sockets delays nobody by more than a round trip) and
    admitted (at most ``max_admitted``). Thread-safe."""

    def __init__(self, max_admitted: int, max_pending: int = MAX_PENDING):
        self.max_admitted, self.max_pending = max_admitted, max_pending
        self._pending: dict[int, object] = {}      # insertion order: the oldest first
        self.admitted = 0
        self._lock = threading.Lock()

    @property
    def pending(self) -> int:
        return len(self._pending)

    def arrive(self, conn: object) -> object | None:
        """A new connection waits for admission; returns the one it pushed out, if any (the
        caller closes that one)."""
        with self._lock:
            evicted = None
            if len(self._pending) >= self.max_pending:
                evicted = self._pending.pop(next(iter(self._pending)))
            self._pending[id(conn)] = conn
            return evicted

    def admit(self, conn: object) -> bool:
        """A pending connection proved itself: True if there is an admitted slot for it (it
        stops being pending either way)."""
        with self._lock:
            self._pending.pop(id(conn), None)
            if self.admitted >= self.max_admitted:
                return False
            self.admitted += 1
            return True

    def leave(self, conn: object, admitted: bool) -> None:
        with self._lock:
            if admitted:
                self.admitted -= 1
            else:
                self._pending.pop(id(conn), None)


class RequestRate:
    """A token bucket: ``rate`` requests per second, ``burst`` at once.

    :meth:`delay` spends one request and says how long the caller should wait first [s]
    (0 while the bucket holds tokens); ``clock`` is injectable for tests."""

    def __init__(self, rate: float = OBSERVER_RATE, burst: int = OBSERVER_BURST, clock=time.monotonic):
        self.rate, self.burst = float(rate), float(burst)
        self._clock = clock
        self._tokens = self.burst
        self._at = clock()
        self._lock = threading.Lock()        # (the shared one is spent from many threads)

    def delay(self) -> float:
        with self._lock:
            now = self._clock()
            self._tokens = min(self.burst, self._tokens + (now - self._at) * self.rate)
            self._at = now
            self._tokens -= 1.0
            return 0.0 if self._tokens >= 0.0 else -self._tokens / self.rate


class ReplyBudget:
    """Replies queued and their bytes; :meth:`fits` says whether one more may be queued."""

    def __init__(self, max_count: int, max_bytes: int = MAX_QUEUED_REPLY_BYTES):
        self.max_count, self.max_bytes = max_count, max_bytes
        self.count = 0
        self.bytes = 0

    def fits(self, size: int) -> bool:
        if self.count == 0:
            return True
        return self.count < self.max_count and self.bytes + size <= self.max_bytes

    def add(self, size: int) -> None:
        self.count += 1
        self.bytes += size

    def remove(self, size: int) -> None:
        self.count -= 1
        self.bytes -= size

    def clear(self) -> None:
        self.count = self.bytes = 0
