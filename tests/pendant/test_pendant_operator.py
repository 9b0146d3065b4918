"""The operator's trust issues of issue 17, driven through the pilot against the real
in-process controller: focus, unsaved work, words, the event log, keys and dialogs."""

from __future__ import annotations

from pendant.widgets.status_bar import StatusBar

from pendant_helpers import press, wait_for

SIZE = (120, 36)


async def started(app, pilot) -> None:
    await wait_for(pilot, lambda: app.snapshot.connected and app.in_control and app.programs, "start-up")


async def test_enter_never_presses_the_estop(app):
    async with app.run_test(size=SIZE) as pilot:
        await started(app, pilot)
        await press(pilot, "f10")
        await wait_for(pilot, lambda: app.snapshot.servo, "servo on")
        button = app.screen.query_one(StatusBar).query_one("#estop-button")
        assert not button.focusable
        for key in ("f2", "f3", "f4", "f6", "f7", "f8", "f1", "f2"):
            await press(pilot, key)
            await pilot.pause(0.1)
            assert app.focused is None or app.focused.id != "estop-button", key
            await press(pilot, "enter")
            await pilot.pause(0.2)
            assert not app.snapshot.estop, f"Enter after {key} pressed the E-stop"
        assert app.snapshot.servo
        # the screen's main widget has the focus on arrival
        expected = {"f3": "editor", "f4": "listing", "f6": "alarm-table", "f7": "drive-table", "f5": "di-1"}
        for key, widget_id in expected.items():
            await press(pilot, key)
            await wait_for(pilot, lambda: app.focused is not None and app.focused.id == widget_id, f"{widget_id} focused after {key}")
        # after a dialog opened and closed, Enter still does not reach the button
        await press(pilot, "f3", "ctrl+o")
        await pilot.pause(0.2)
        await press(pilot, "escape")
        await pilot.pause(0.2)
        await press(pilot, "enter")
        await pilot.pause(0.2)
        assert not app.snapshot.estop
        await press(pilot, "f12")  # the key still presses it
        await wait_for(pilot, lambda: app.snapshot.estop, "the E-stop pressed by F12")
