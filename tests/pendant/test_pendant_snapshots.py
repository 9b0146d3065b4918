"""What every screen looks like, against a lockstep controller (same state every run).

Update with ``pytest tests/pendant/test_snapshots.py --snapshot-update`` after a deliberate
layout change, and look at the report before committing.
"""

from __future__ import annotations

import asyncio
import time

import pytest
from textual.widgets import Input

from pendant.app import PendantApp
from pendant.connection import Connection
from pendant.widgets.frame_monitor import FrameMonitor


from pendant.embedded import ManualLockstep, TakingTurns
from pendant_helpers import make_controller, wait_for

#: the sizes an operator gets: an SSH terminal, a laptop window, a big screen
SIZES = [pytest.param((80, 24), id="80x24"), pytest.param((100, 30), id="100x30"), pytest.param((160, 50), id="160x50")]
FOLDER = "/srv/cell/programs"  # shown instead of the test's tmp folder (the same in every run)


#: The arm on the flange in the drives screen's pictures: 4 kg, 60 mm out along the flange's z.
PAYLOAD_KG, PAYLOAD_Z_MM = 4.0, 60.0


@pytest.fixture
def plant() -> str:
    """The emulated drives' plant (a test parametrizes it to "dynamics": gravity, brakes)."""
    return "inertia"


@pytest.fixture
def lockstep(programs_dir, plant):
    options = None
    if plant == "dynamics":
        from controller.robot.dynamics import Payload

        options = {"plant": "dynamics", "payload": Payload.of(PAYLOAD_KG, (0.0, 0.0, PAYLOAD_Z_MM * 1e-3))}
    vc = make_controller(programs_dir, "lockstep", options)
    yield vc
    vc.shutdown()


@pytest.fixture
def clock(lockstep) -> ManualLockstep:
    return ManualLockstep(lockstep)


@pytest.fixture
def still_app(lockstep, clock):
    session = lockstep.connect()
    lockstep.advance(0.2)
    app = PendantApp(Connection(TakingTurns(session, clock), description="lockstep controller"))
    yield app
    app.connection.close()


def shows_latest(app, lockstep) -> bool:
    """The app shows the last state the controller published (it publishes every 0.05 s)."""
    return lockstep.time - app.snapshot.time < 0.05 - 1e-9


def settled(app, lockstep, clock):
    """A run_before: the app in control, servo on, half a second on, the latest state shown."""

    async def run_before(pilot) -> None:
        app.programs_folder = FOLDER
        await wait_for(pilot, lambda: app.in_control and app.programs, "start-up commands")
        reply = await asyncio.to_thread(app.connection.command, "servo_on")
        assert reply.ok, reply.error
        clock.advance(0.5)
        await wait_for(pilot, lambda: shows_latest(app, lockstep), "the latest state shown")

    return run_before


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("mode", ["help", "jog", "io", "views"])
def test_plain_screens(snap_compare, still_app, lockstep, clock, mode, size):
    base = settled(still_app, lockstep, clock)

    async def run_before(pilot) -> None:
        await base(pilot)
        await still_app.switch_mode(mode)
        await pilot.pause()
        await pilot.pause()

    assert snap_compare(still_app, terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES)
def test_jog_screen_with_a_load(snap_compare, still_app, lockstep, clock, size):
    """The active payload beside the jog frame (4 kg, 60 mm out along the flange's z)."""
    base = settled(still_app, lockstep, clock)

    async def run_before(pilot) -> None:
        reply = await asyncio.to_thread(still_app.connection.command, "set_load", mass=PAYLOAD_KG, cz=PAYLOAD_Z_MM)
        assert reply.ok, reply.error
        await base(pilot)
        await wait_for(pilot, lambda: still_app.snapshot.payload is not None, "the load in the state")
        await pilot.pause()
        await pilot.pause()

    assert snap_compare(still_app, terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", [pytest.param((80, 24), id="80x24")])
def test_load_dialog(snap_compare, still_app, lockstep, clock, size):
    """L on the jog screen: the payload dialog with a wrong field named, whole at 80x24."""
    from pendant.screens.load_dialog import LoadDialog
    from pendant_helpers import press

    base = settled(still_app, lockstep, clock)

    async def run_before(pilot) -> None:
        await base(pilot)
        still_app.clear_notifications()
        await press(pilot, "l")
        await wait_for(pilot, lambda: isinstance(still_app.screen, LoadDialog), "the payload dialog")
        for field in still_app.screen.query(Input):     # a blinking cursor is there or not by the clock
            field.cursor_blink = False
        await press(pilot, "4", "enter", "a", "b", "c", "enter", "enter", "enter")
        await wait_for(pilot, lambda: "not a number" in str(still_app.screen.query_one("#load-error").content), "the error shown")
        await pilot.pause()

    assert snap_compare(still_app, terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES)
def test_program_screen(snap_compare, still_app, lockstep, clock, size):
    """With three errors typed in: the error panel lists them all (it scrolls)."""
    base = settled(still_app, lockstep, clock)

    async def run_before(pilot) -> None:
        await base(pilot)
        await still_app.switch_mode("program")
        screen = still_app.screen
        screen.editor.cursor_blink = False
        screen.open("lemniscate")
        await wait_for(pilot, lambda: screen.program_name == "lemniscate" and "no errors" in str(screen.query_one("#program-errors").content), "lemniscate open and checked")
        row = next(i for i, line in enumerate(screen.editor.document.lines) if line.strip().startswith("WAIT"))
        screen.editor.insert("  MOVJ NOWHERE\n  MOVL P1 V=-5mm/s\n", (row, 0))
        await wait_for(pilot, lambda: len(screen.editor.errors) >= 3, "the errors checked")
        screen.editor.focus()
        screen.editor.move_cursor((row, 0))
        # the focus lands through a message: on a busy host the capture came first (no cursor)
        await wait_for(pilot, lambda: screen.editor.has_focus and screen.editor.cursor_location == (row, 0), "the editor focused at the WAIT line")
        await pilot.pause()

    assert snap_compare(still_app, terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES)
def test_run_screen(snap_compare, still_app, lockstep, clock, size):
    base = settled(still_app, lockstep, clock)

    async def run_before(pilot) -> None:
        await base(pilot)
        still_app.send("load_program", program="lemniscate")
        await wait_for(pilot, lambda: lockstep.snapshot().get("program") == "lemniscate", "lemniscate loaded", timeout=60)
        clock.advance(0.05)
        await wait_for(pilot, lambda: still_app.snapshot.program == "lemniscate", "the loaded program shown")
        await still_app.switch_mode("run")
        screen = still_app.screen
        screen.listing.cursor_blink = False
        await wait_for(pilot, lambda: screen.listing_program == "lemniscate" and "MOVS" in screen.listing.text, "the listing")
        await pilot.pause()

    assert snap_compare(still_app, terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES)
def test_alarms_screen(snap_compare, still_app, lockstep, clock, size, monkeypatch):
    base = settled(still_app, lockstep, clock)
    monkeypatch.setenv("TZ", "UTC")
    time.tzset()

    async def run_before(pilot) -> None:
        await base(pilot)
        still_app.send("inject_fault", axis=3, kind="encoder")
        await wait_for(pilot, lambda: not still_app.workers, "the command sent")
        clock.advance(0.3)
        await wait_for(pilot, lambda: any(a.axis == 3 for a in still_app.snapshot.alarms) and shows_latest(still_app, lockstep), "the alarm shown")
        # wall-clock times differ per run: pin them to one instant (the table shows hh:mm:ss.mmm)
        still_app.alarm_walls = {a.id: 1_781_000_000.125 + a.time for a in still_app.snapshot.alarms}
        await still_app.switch_mode("alarms")
        still_app.clear_notifications()
        # the event log names session ids (counted per process) and times: leave it out of the picture
        still_app.screen.query_one("#event-log").clear()
        await pilot.pause()
        await pilot.pause()

    try:
        assert snap_compare(still_app, terminal_size=size, run_before=run_before)
    finally:
        monkeypatch.undo()
        time.tzset()


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("plant", ["dynamics"])
def test_drives_screen(snap_compare, still_app, lockstep, clock, size, plant):
    """On the dynamics plant with a 4 kg payload (the program's LOAD told the controller): the
    brakes open, each axis's torque holding the arm (% of rated), the payload line."""
    base = settled(still_app, lockstep, clock)

    async def run_before(pilot) -> None:
        reply = await asyncio.to_thread(still_app.connection.command, "set_load", mass=PAYLOAD_KG, cz=PAYLOAD_Z_MM)
        assert reply.ok, reply.error
        await base(pilot)
        await still_app.switch_mode("drives")
        await wait_for(pilot, lambda: any(s.monitor_frames for s in lockstep.hub.sessions), "frame monitoring on")
        clock.advance(0.1)
        monitor = still_app.screen.query_one(FrameMonitor)
        await wait_for(pilot, lambda: monitor.received > 0 and shows_latest(still_app, lockstep), "frames in the monitor")
        # the figures (torque, bus counters) are drawn at their own pace: those of the last state
        await wait_for(pilot, lambda: still_app.screen.figures_time == still_app.snapshot.time, "the latest figures drawn")
        await wait_for(pilot, lambda: still_app.screen.collision_map is not None, "the collision map")
        await pilot.pause(0.4)  # the monitor redraws at a few Hz

    assert snap_compare(still_app, terminal_size=size, run_before=run_before)
