"""A controller inside the pendant's process, in lockstep paced to the wall clock.

The cabinet's realtime loop shares the GIL with the UI when both live in one process, and then
misses drive heartbeats whenever the UI renders; that is why ``pendant`` starts the cabinet as a
process of its own. For debugging, tests and the web demo, ``pendant --in-process`` runs the
controller here instead, on the runtime's lockstep clock advanced by a thread at wall-clock pace
(:class:`PacedLockstep`): the controller's watchdogs (enabling 0.25 s, jog 0.2 s) keep their
meaning for the pendant's refresh threads, and a stall of the UI slows simulated time instead of
faulting the drives. A lockstep controller has one bus thread, so commands take turns with the
cycles (:class:`TakingTurns`).
"""

from __future__ import annotations

import threading
import time
from typing import Any


class PacedLockstep:
    """Advance a lockstep controller at about wall-clock pace on a thread of its own.

    The in-process controller shares the GIL with the app under test; its realtime loop then
    misses heartbeats whenever the UI renders. Simulated time paced to the wall clock keeps the
    controller's watchdogs (enabling 0.25 s, jog 0.2 s) meaningful for the pendant's refresh
    threads, without faults that only the test arrangement causes. Time lost to a stall is
    dropped, never caught up in a burst (a burst would outrun the pendant's refreshes).
    """

    MAX_LAG = 0.02  # s of simulated time run at once to catch up

    def __init__(self, controller: Any) -> None:
        self.controller = controller
        self.lock = threading.Lock()  # lockstep has one bus thread: commands and cycles take turns
        self.waiting = 0  # commands waiting for the lock (the pacer yields to them)
        self._stop = threading.Event()
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="paced-lockstep", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        vc = self.controller
        period = vc.period
        wall0, sim0 = time.monotonic(), vc.time
        try:
            while not self._stop.is_set():
                lag = (time.monotonic() - wall0) - (vc.time - sim0)
                if lag > self.MAX_LAG:  # stalled: forget the lost time
                    wall0 += lag - self.MAX_LAG
                    lag = self.MAX_LAG
                if self.waiting:  # a command wants its turn: let it go first
                    self._stop.wait(0.0005)
                elif lag >= period:
                    with self.lock:
                        vc.advance(period * int(lag / period))
                else:
                    self._stop.wait(period - lag)
        except BaseException as exc:  # surfaces in the test through the app's lost connection
            self.error = exc

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=10)


class ManualLockstep:
    """A lockstep controller advanced by the test (same state every run), taking turns with
    the app's commands like :class:`PacedLockstep`."""

    def __init__(self, controller: Any) -> None:
        self.controller = controller
        self.lock = threading.Lock()
        self.waiting = 0

    def advance(self, seconds: float) -> None:
        with self.lock:
            self.controller.advance(seconds)


class TakingTurns:
    """A controller session whose commands take turns with the pacer's cycles (a lockstep
    controller is single-threaded: a command such as servo_on runs bus cycles itself)."""

    def __init__(self, session: Any, pacer: "PacedLockstep | ManualLockstep") -> None:
        self._session = session
        self._pacer = pacer
        self._lock = pacer.lock
        self._count = threading.Lock()

    def command(self, name: str, **args: Any) -> Any:
        with self._count:
            self._pacer.waiting += 1
        try:
            with self._lock:
                return self._session.command(name, **args)
        finally:
            with self._count:
                self._pacer.waiting -= 1

    def events(self) -> Any:
        return self._session.events()

    @property
    def closed(self) -> bool:
        return self._session.closed

    def close(self) -> None:
        with self._lock:
            self._session.close()
