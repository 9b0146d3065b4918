"""Fixtures: the real app on the real in-process controller, in lockstep: paced to the wall
clock for the pilot tests, advanced by hand where a screen must look the same every run."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pendant.app import PendantApp
from pendant.connection import Connection
from pendant.embedded import PacedLockstep, TakingTurns
from pendant_helpers import REPO, make_controller



@pytest.fixture(autouse=True)
def state_folder(tmp_path: Path, monkeypatch) -> Path:
    """The pendant's per-user state folder (autosave copies) inside the test's tmp folder."""
    folder = tmp_path / "state"
    monkeypatch.setenv("XDG_STATE_HOME", str(folder))
    return folder


@pytest.fixture
def programs_dir(tmp_path: Path) -> Path:
    """A copy of the shipped programs/ (tests save and teach into it)."""
    target = tmp_path / "programs"
    target.mkdir()
    for prg in (REPO / "programs").glob("*.prg"):
        shutil.copy(prg, target / prg.name)
    return target


@pytest.fixture
def drive_options() -> dict | None:
    """Options of the emulated drives (a test module overrides it: ``{"plant": "dynamics"}``);
    None: ``make_controller``'s inertia-only plant, which the pendant's screens and pilots were
    written against (their figures and snapshots assume it, and it is the cheaper one for CI)."""
    return None


@pytest.fixture
def paced(programs_dir: Path, drive_options):
    vc = make_controller(programs_dir, "lockstep", drive_options)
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
