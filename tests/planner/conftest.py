"""Shared fixtures and checks of the planner tests."""

from __future__ import annotations

import pytest

from controller.planner import Planner
from controller.robot import load_robot


@pytest.fixture(scope="session")
def robot():
    return load_robot("sr4c")


@pytest.fixture(scope="session")
def planner(robot):
    return Planner(robot, period=0.004)


@pytest.fixture(scope="session")
def q_start(robot):
    """A comfortable start: home (wrist bent 30 deg), TCP at (385, 0, 654) mm."""
    return robot.home.copy()
