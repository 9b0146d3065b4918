"""Fixtures: the real app on the real in-process controller, in lockstep: paced to the wall
clock for the pilot tests, advanced by hand where a screen must look the same every run."""

from __future__ import annotations

import itertools
import os
import shutil
import threading
import time
from pathlib import Path

import pytest

from pendant.app import PendantApp
from pendant.connection import Connection

REPO = Path(__file__).resolve().parents[2]
_channels = itertools.count()


def unique_channel() -> str:
    return f"pendant-test-{os.getpid()}-{next(_channels)}"


@pytest.fixture
def programs_dir(tmp_path: Path) -> Path:
    """A copy of the shipped programs/ (tests save and teach into it)."""
    target = tmp_path / "programs"
    target.mkdir()
    for prg in (REPO / "programs").glob("*.prg"):
        shutil.copy(prg, target / prg.name)
    return target


def make_controller(programs_dir: Path, clock: str):
    from pendant.processes import virtual_controller_class

    VirtualController = virtual_controller_class()

    return VirtualController(robot="sr4c", programs_dir=programs_dir, clock=clock, channel=unique_channel())


class PacedLockstep:
    """Advance a lockstep controller at about wall-clock pace on a thread of its own.

    The in-process controller shares the GIL with the app under test; its realtime loop then
    misses heartbeats whenever the UI renders. Simulated time paced to the wall clock keeps the
    controller's watchdogs (enabling 0.25 s, jog 0.2 s) meaningful for the pendant's refresh
    threads, without faults that only the test arrangement causes. Time lost to a stall is
    dropped, never caught up in a burst (a burst would outrun the pendant's refreshes).
    """

    MAX_LAG = 0.02  # s of simulated time run at once to catch up

    def __init__(self, controller) -> None:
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

    def __init__(self, controller) -> None:
        self.controller = controller
        self.lock = threading.Lock()
        self.waiting = 0

    def advance(self, seconds: float) -> None:
        with self.lock:
            self.controller.advance(seconds)


class TakingTurns:
    """A controller session whose commands take turns with the pacer's cycles (a lockstep
    controller is single-threaded: a command such as servo_on runs bus cycles itself)."""

    def __init__(self, session, pacer: PacedLockstep) -> None:
        self._session = session
        self._pacer = pacer
        self._lock = pacer.lock
        self._count = threading.Lock()

    def command(self, name: str, **args):
        with self._count:
            self._pacer.waiting += 1
        try:
            with self._lock:
                return self._session.command(name, **args)
        finally:
            with self._count:
                self._pacer.waiting -= 1

    def events(self):
        return self._session.events()

    @property
    def closed(self) -> bool:
        return self._session.closed

    def close(self) -> None:
        with self._lock:
            self._session.close()


@pytest.fixture
def paced(programs_dir: Path):
    vc = make_controller(programs_dir, "lockstep")
    pacer = PacedLockstep(vc)
    yield vc, pacer
    pacer.stop()
    vc.shutdown()
    if pacer.error is not None:
        raise pacer.error


@pytest.fixture
def app(paced) -> PendantApp:
    controller, pacer = paced
    pendant = PendantApp(Connection(TakingTurns(controller.connect(), pacer), description="test controller"))
    yield pendant
    pendant.connection.close()
