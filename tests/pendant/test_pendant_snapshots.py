"""What every screen looks like, against a lockstep controller (same state every run).

Update with ``pytest tests/pendant/test_snapshots.py --snapshot-update`` after a deliberate
layout change, and look at the report before committing.
"""

from __future__ import annotations

import pytest

from pendant.app import PendantApp
from pendant.connection import Connection
from pendant.widgets.frame_monitor import FrameMonitor

from conftest import make_controller
from pendant_helpers import wait_for

SIZE = (120, 36)


@pytest.fixture
def lockstep(programs_dir):
    vc = make_controller(programs_dir, "lockstep")
    yield vc
    vc.shutdown()


@pytest.fixture
def still_app(lockstep):
    session = lockstep.connect()
    session.command("take_control")
    session.command("servo_on")
    lockstep.advance(0.5)
    session.command("release_control")
    app = PendantApp(Connection(session, description="lockstep controller"))
    yield app
    app.connection.close()


def settled(app, lockstep):
    """A run_before that waits until the app shows the controller's current state."""

    async def run_before(pilot) -> None:
        await wait_for(pilot, lambda: app.in_control and app.programs, "start-up commands")
        await wait_for(pilot, lambda: abs(app.snapshot.time - lockstep.time) < 1e-9, "the latest state shown")

    return run_before


@pytest.mark.parametrize("mode", ["help", "jog", "io", "views"])
def test_plain_screens(snap_compare, still_app, lockstep, mode):
    base = settled(still_app, lockstep)

    async def run_before(pilot) -> None:
        await base(pilot)
        await still_app.switch_mode(mode)
        await pilot.pause()
        await pilot.pause()

    assert snap_compare(still_app, terminal_size=SIZE, run_before=run_before)


def test_program_screen(snap_compare, still_app, lockstep):
    base = settled(still_app, lockstep)

    async def run_before(pilot) -> None:
        await base(pilot)
        await still_app.switch_mode("program")
        screen = still_app.screen
        screen.editor.cursor_blink = False
        screen.open("lemniscate")
        await wait_for(pilot, lambda: screen.program_name == "lemniscate" and screen.query_one("#program-errors").has_class("has-errors") is False and "no errors" in str(screen.query_one("#program-errors").content), "lemniscate open and checked")
        screen.editor.focus()
        await pilot.pause()

    assert snap_compare(still_app, terminal_size=SIZE, run_before=run_before)


def test_run_screen(snap_compare, still_app, lockstep):
    base = settled(still_app, lockstep)

    async def run_before(pilot) -> None:
        await base(pilot)
        still_app.send("load_program", program="lemniscate")
        await wait_for(pilot, lambda: lockstep.program_name == "lemniscate", "lemniscate loaded")
        lockstep.advance(0.05)
        await wait_for(pilot, lambda: still_app.snapshot.program == "lemniscate", "the loaded program shown")
        await still_app.switch_mode("run")
        screen = still_app.screen
        screen.listing.cursor_blink = False
        await wait_for(pilot, lambda: screen.listing_program == "lemniscate" and "MOVS" in screen.listing.text, "the listing")
        await pilot.pause()

    assert snap_compare(still_app, terminal_size=SIZE, run_before=run_before)


def test_alarms_screen(snap_compare, still_app, lockstep):
    base = settled(still_app, lockstep)

    async def run_before(pilot) -> None:
        await base(pilot)
        still_app.send("inject_fault", axis=3, kind="following_error")
        await wait_for(pilot, lambda: bool(lockstep.alarms.active()) if hasattr(lockstep.alarms, "active") else True, "the fault injected")
        lockstep.advance(0.3)
        await wait_for(pilot, lambda: any(a.axis == 3 for a in still_app.snapshot.alarms) and abs(still_app.snapshot.time - lockstep.time) < 1e-9, "the alarm shown")
        await still_app.switch_mode("alarms")
        still_app.clear_notifications()
        await pilot.pause()
        await pilot.pause()

    assert snap_compare(still_app, terminal_size=SIZE, run_before=run_before)


def test_drives_screen(snap_compare, still_app, lockstep):
    base = settled(still_app, lockstep)

    async def run_before(pilot) -> None:
        await base(pilot)
        await still_app.switch_mode("drives")
        await wait_for(pilot, lambda: any(s.monitor_frames for s in lockstep.sessions), "frame monitoring on")
        lockstep.advance(0.1)
        monitor = still_app.screen.query_one(FrameMonitor)
        await wait_for(pilot, lambda: monitor.received > 0 and abs(still_app.snapshot.time - lockstep.time) < 1e-9, "frames in the monitor")
        await pilot.pause(0.3)  # the monitor redraws at 5 Hz

    assert snap_compare(still_app, terminal_size=SIZE, run_before=run_before)
