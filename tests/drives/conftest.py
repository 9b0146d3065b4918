"""Fixtures of the drive tests: those of the bus tests (the robot, a channel per test, no
threads left behind, a private state folder), shared rather than repeated, and raw frames on
simulated bus time."""

import pytest

from controller.fieldbus.virtual_bus import CellVirtualBus
from tests.bus.conftest import bus_threads, channel, no_threads_left_behind, private_state_dir, robot  # noqa: F401
from tests.drives.conformance import SteppedSync


@pytest.fixture
def stepped(channel):
    """A :class:`~tests.drives.conformance.SteppedSync` on the channel, its frames tagged as
    the master's (the tag a cell's master network gives its bus), so that drives in lockstep
    take their stamps for bus time."""
    bus = CellVirtualBus(channel=channel, preserve_timestamps=True)
    bus.tag = ("cell", "master")
    sync = SteppedSync(bus)
    try:
        yield sync
    finally:
        sync.shutdown()
