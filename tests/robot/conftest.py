"""Shared fixtures of the robot tests: the SR4C and seeded random joints."""

import numpy as np
import pytest

from controller.robot import load_robot


@pytest.fixture(scope="session")
def sr4c():
    return load_robot("sr4c")


@pytest.fixture(scope="session")
def random_joints(sr4c):
    """10,000 seeded joint vectors uniformly inside the SR4C's limits, (10000, 6) rad."""
    rng = np.random.default_rng(20261212)
    return rng.uniform(sr4c.limits.lower, sr4c.limits.upper, size=(10_000, 6))
