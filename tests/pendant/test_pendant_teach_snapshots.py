"""What the teaching tools' screens look like, against a lockstep controller (same state every
run): the calibration screen after four recorded touches and the calculated tool, and the run
screen's cycle-time panel after two cycles.

Update with ``pytest tests/pendant/test_pendant_teach_snapshots.py --snapshot-update`` after a
deliberate layout change, and look at the report before committing.
"""

from __future__ import annotations

import asyncio

import numpy as np
import pytest

from pendant.app import PendantApp
from pendant.connection import Connection
from pendant.embedded import ManualLockstep, TakingTurns
from pendant.screens.calibration import CalibrationScreen
from pendant_helpers import make_controller, wait_for
from test_pendant_teach_tools import TDEMO, _touch_joints

from controller.motion.rotations import pose_to_matrix

SIZE = (120, 36)


@pytest.fixture
def lockstep(programs_dir):
    vc = make_controller(programs_dir, "lockstep")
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


async def command(app, name, **args):
    reply = await asyncio.to_thread(app.connection.command, name, **args)
    assert reply.ok, f"{name}: {reply.error}"
    return reply.data


async def run_until(app, lockstep, clock, predicate, what, enabling=False, limit=120.0):
    """Advance the controller 0.1 s at a time (refreshing the enabling switch) until ``predicate``."""
    for _ in range(int(limit / 0.1)):
        if predicate():
            return
        if enabling:
            await command(app, "enabling", state="enabled")
        clock.advance(0.1)
    raise AssertionError(f"never happened: {what}")


async def settle(app, lockstep, clock, pilot):
    await wait_for(pilot, lambda: lockstep.time - app.snapshot.time < 0.05 - 1e-9, "the latest state shown")
    app.clear_notifications()
    await pilot.pause()
    await pilot.pause()


def test_calibration_screen(snap_compare, still_app, lockstep, clock, programs_dir):
    tool = pose_to_matrix(np.array([0.012, -0.025, 0.180, 0.0, 0.0, 0.0]))
    touches = _touch_joints(tool, np.array([0.45, 0.05, 0.35]), [(0, 0, 0), (35, 0, 0), (0, 35, 90), (-30, -30, 180)])
    points = "\n".join(f"  T{i + 1} = JOINT(" + ", ".join(f"{v:.6f}" for v in q) + ")" for i, q in enumerate(touches))
    moves = "\n".join(f"  MOVJ T{i + 1} VJ=50% FINE" for i in range(4))
    (programs_dir / "touches.prg").write_text(f"PROGRAM touches\n{moves}\nEND\n\nPOINTS\n{points}\n")
    app = still_app

    async def run_before(pilot) -> None:
        await wait_for(pilot, lambda: app.in_control and app.programs, "start-up commands")
        await command(app, "servo_on")
        await command(app, "set_mode", mode="T2")
        await app.switch_mode("jog")
        await pilot.pause()
        app.screen.action_calibrate()
        await wait_for(pilot, lambda: isinstance(app.screen, CalibrationScreen), "the calibration screen")
        screen = app.screen
        for i in range(4):
            await command(app, "enabling", state="enabled")
            await command(app, "move_to_point", program="touches", line=i + 2)
            clock.advance(0.05)
            await run_until(app, lockstep, clock, lambda: lockstep.kernel.machine.state.value == "idle", f"touch {i + 1}", enabling=True)
            screen.action_record()
            await wait_for(pilot, lambda: len(screen.wizard.touches) == i + 1, f"touch {i + 1} recorded")
        await command(app, "enabling", state="released")
        screen.action_calculate()
        await wait_for(pilot, lambda: screen.wizard.result is not None, "the tool calculated")
        clock.advance(0.1)
        await settle(app, lockstep, clock, pilot)

    assert snap_compare(app, terminal_size=SIZE, run_before=run_before)


def test_run_screen_with_cycle_times(snap_compare, still_app, lockstep, clock, programs_dir):
    (programs_dir / "tdemo.prg").write_text(TDEMO)
    app = still_app

    async def run_before(pilot) -> None:
        await wait_for(pilot, lambda: app.in_control and app.programs, "start-up commands")
        await command(app, "servo_on")
        await command(app, "set_mode", mode="AUTO")
        await command(app, "load_program", program="tdemo")
        for _ in range(2):
            await command(app, "run")
            await run_until(app, lockstep, clock, lambda: lockstep.kernel.supervisor.program_state == "done", "the cycle to end")
        clock.advance(0.1)
        await app.switch_mode("run")
        screen = app.screen
        screen.listing.cursor_blink = False
        await wait_for(pilot, lambda: screen.listing_program == "tdemo" and "MOVL P2" in screen.listing.text, "the listing")
        await wait_for(pilot, lambda: screen.query_one("#cycle-times").display, "the cycle-time panel")
        await settle(app, lockstep, clock, pilot)

    assert snap_compare(app, terminal_size=SIZE, run_before=run_before)
