"""One client's inbox of events, the same for an in-process session and a socket client."""

from __future__ import annotations

import queue
import threading
from typing import Callable

from controller.runtime.wire.jsonrpc import Event


class EventInbox:
    """Where one client's events go: to its subscribers if it has any, else to a bounded queue.

    The queue never blocks the publisher: when a slow reader lets it fill up, the oldest event
    is dropped to make room (state snapshots supersede one another).
    """

    def __init__(self, max_events: int = 2000):
        self.queue: queue.Queue[Event] = queue.Queue(maxsize=max_events)
        self._subscribers: list[Callable[[Event], None]] = []
        self._lock = threading.Lock()

    def subscribe(self, fn: Callable[[Event], None]) -> None:
        with self._lock:
            self._subscribers.append(fn)

    def put(self, event: Event) -> None:
        with self._lock:
            subscribers = list(self._subscribers)
        if subscribers:
            for fn in subscribers:
                fn(event)
            return
        while True:
            try:
                self.queue.put_nowait(event)
                return
            except queue.Full:
                try:
                    self.queue.get_nowait()
                except queue.Empty:
                    pass
