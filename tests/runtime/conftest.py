"""Fixtures: a lockstep cabinet (six emulated drives on a virtual bus of its own) and programs."""

from __future__ import annotations

import itertools
import os

import pytest

from controller.runtime import VirtualController
from runtime_helpers import FAST, MOVES, WAITS, Operator

_channels = itertools.count()


@pytest.fixture
def programs(tmp_path):
    folder = tmp_path / "programs"
    folder.mkdir()
    for name, text in (("moves", MOVES), ("fast", FAST), ("waits", WAITS)):
        (folder / f"{name}.prg").write_text(text)
    return folder


@pytest.fixture
def plant():
    """The cabinet's plant: None, its default (the dynamics plant); a test about the
    inertia-only plant's behaviour parametrizes ``plant`` with ``"inertia"``."""
    return None


@pytest.fixture
def cabinet(programs, tmp_path, plant):
    c = VirtualController(clock="lockstep", programs_dir=programs, alarm_log=tmp_path / "alarms.log",
                          channel=f"rt-test-{os.getpid()}-{next(_channels)}", plant=plant)
    yield c
    c.shutdown()


@pytest.fixture
def op(cabinet):
    return Operator(cabinet)
