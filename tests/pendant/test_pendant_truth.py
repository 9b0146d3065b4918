"""The pendant never behind the controller (issue 26): the status bar above a dialog, the
enabling switch as the controller has it, one toast per cause, no E-stop by accident."""

from __future__ import annotations

from dataclasses import replace

from pendant.screens.base import PendantScreen
from pendant.screens.load_dialog import LoadDialog
from pendant.snapshot import Snapshot
from pendant.widgets.status_bar import StatusBar, status_text

from pendant_helpers import press, visible_text, wait_for
from test_pendant_pilot import SIZE, ready_to_move


def bar_of(screen: PendantScreen) -> str:
    return visible_text(screen.query_one(StatusBar).query_one("#status-text"))


async def test_f12_under_an_open_dialog_shows_estop_in_the_status_bar_at_once(app):
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "l")                      # the payload dialog over the jog screen
        await wait_for(pilot, lambda: isinstance(app.screen, LoadDialog), "the payload dialog")
        jog = app.screen_stack[-2]
        await press(pilot, "f12")
        await wait_for(pilot, lambda: app.snapshot.estop, "the controller's E-stop in a state event")
        # the same state event that showed the E-stop shows it under the dialog
        assert isinstance(app.screen, LoadDialog)
        assert "E-STOP" in bar_of(jog) and "EN RELEASED" in bar_of(jog), bar_of(jog)
        assert str(jog.query_one("#estop-button").label) == "E-STOP ■"


async def test_ctrl_p_enter_runs_nothing_that_moves_or_stops_and_f12_works_in_the_palette(app):
    from textual.command import CommandPalette

    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.in_control and app.snapshot.connected, "control")
        await press(pilot, "f10")
        await wait_for(pilot, lambda: app.snapshot.servo, "servo on")
        mode = app.snapshot.mode
        for typed in ((), ("e",), ("s", "t", "o", "p"), ("e", "m")):
            await press(pilot, "ctrl+p")
            await wait_for(pilot, lambda: isinstance(app.screen, CommandPalette), "the palette")
            await press(pilot, *typed, "enter")
            await pilot.pause(0.5)
            assert not app.snapshot.estop, f"Ctrl+P {''.join(typed)} Enter pressed the E-stop"
            assert app.snapshot.enabling == "released" and not app.enabling_held and app.snapshot.mode == mode, typed
            while len(app.screen_stack) > 1:
                await press(pilot, "escape")
                await pilot.pause(0.1)
        await press(pilot, "ctrl+p")
        await wait_for(pilot, lambda: isinstance(app.screen, CommandPalette), "the palette")
        await press(pilot, "f12")                    # one key, whatever is open
        await wait_for(pilot, lambda: app.snapshot.estop, "the E-stop pressed by F12 over the palette")


async def test_a_release_by_the_controller_is_the_pendants_too_and_f9_enables_again(app, paced):
    controller, pacer = paced
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        app.clear_notifications()
        for _ in range(3):   # the controller's watchdog fires again and again (a loaded desktop)
            with pacer.lock:
                controller.kernel.poll_enabling(controller.kernel.time + 1.0)
                controller.kernel.emit("state", controller.kernel.raw_state())
            await pilot.pause(0.2)
        await wait_for(pilot, lambda: not app.enabling_held, "the pendant to let go of the switch the controller released")
        await pilot.pause(0.5)
        assert app.snapshot.enabling == "released"   # the pendant no longer re-enables it by itself
        toasts = [str(n.message) for n in app._notifications]
        about = [t for t in toasts if "enabling" in t]
        assert len(about) == 1 and "press F9" in about[0] and "hold F9" not in about[0], toasts
        await press(pilot, "f9")                     # the key the toast names enables it again
        await wait_for(pilot, lambda: app.snapshot.enabling == "enabled", "enabled again by F9")


def test_after_an_estop_reset_the_bar_no_longer_says_the_estop_is_pressed():
    held = replace(Snapshot(connected=True), state="held", hold_reason="E-stop pressed", estop=True)
    assert "E-stop pressed" in status_text(held, "RUN", True).plain
    released = replace(held, estop=False)
    assert "E-stop pressed" not in status_text(released, "RUN", True).plain
    assert "after the E-stop" in status_text(released, "RUN", True).plain
