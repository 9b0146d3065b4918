"""Fixtures of the drive tests: those of the bus tests (the robot, a channel per test, no
threads left behind, a private state folder), shared rather than repeated."""

from tests.bus.conftest import bus_threads, channel, no_threads_left_behind, private_state_dir, robot  # noqa: F401
