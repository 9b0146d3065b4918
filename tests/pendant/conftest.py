"""Fixtures: the real app on the real in-process controller (realtime, as the pendant runs it;
lockstep where a screen must look the same every run)."""

from __future__ import annotations

import itertools
import os
import shutil
import time
from pathlib import Path
from typing import Callable

import pytest
from rich.console import Console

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
    from controller.runtime import VirtualController

    return VirtualController(robot="sr4c", programs_dir=programs_dir, clock=clock, channel=unique_channel())


@pytest.fixture
def controller(programs_dir: Path):
    vc = make_controller(programs_dir, "realtime")
    yield vc
    vc.shutdown()


@pytest.fixture
def app(controller) -> PendantApp:
    pendant = PendantApp(Connection(controller.connect(), description="test controller"))
    yield pendant
    pendant.connection.close()


async def wait_for(pilot, predicate: Callable[[], bool], what: str, timeout: float = 20.0) -> None:
    """Let the app run until ``predicate()`` holds (bounded: fails saying what never happened)."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout:g} s waiting for: {what}")
        await pilot.pause(0.05)


def visible_text(widget) -> str:
    """What a Static-like widget shows, as plain text at its width."""
    console = Console(width=max(widget.size.width, 40), record=True, color_system=None, file=open(os.devnull, "w"))
    console.print(widget.render())
    return console.export_text()
