"""Fixtures of the bus tests: the SR4C robot, a channel per test, a started lockstep cell."""

from __future__ import annotations

import itertools
import threading
import time

import pytest

from controller.bus import CanopenMaster
from controller.drives import emulate_drives
from controller.robot import load_robot

_numbers = itertools.count()


@pytest.fixture(scope="session")
def robot():
    return load_robot("sr4c")


@pytest.fixture
def channel(request):
    """A virtual channel of this test alone."""
    return f"test-bus-{next(_numbers)}-{request.node.name}"


@pytest.fixture
def cell(robot, channel):
    """Six drives and a started lockstep master: (drives, master)."""
    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel) as master:
            master.start()
            yield drives, master


@pytest.fixture
def bus_threads():
    """A function listing the threads our bus parts start (notifiers, the drives' service)."""
    return _bus_threads


def _bus_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate()
            if t is not threading.main_thread() and ("drives-" in t.name or "can.notifier" in t.name.lower()
                                                     or "Notifier" in t.name)]


@pytest.fixture(autouse=True)
def private_state_dir(tmp_path, monkeypatch):
    """Parameters a test stores (0x1010) go to its own folder, never the user's state dir."""
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))


@pytest.fixture(autouse=True)
def no_threads_left_behind():
    """Every bus test must leave no notifier or drive thread running once it is done."""
    before = set(_bus_threads())
    yield
    end = time.monotonic() + 2.0
    while set(_bus_threads()) - before and time.monotonic() < end:
        time.sleep(0.01)
    left = set(_bus_threads()) - before
    assert not left, f"threads left behind: {[t.name for t in left]}"
