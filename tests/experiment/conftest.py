"""Fixtures of the experiment tests: the SR4C robot."""

from __future__ import annotations

import pytest

from controller.robot import load_robot


@pytest.fixture(scope="session")
def robot():
    return load_robot("sr4c")
