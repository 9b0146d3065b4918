"""The keep-alives hold on a slow link (a loaded desktop answered in 0.15-0.4 s), the controller
still releases the switch within its watchdog when the pendant stops, and an idle run screen
does not redraw its cycle-time panel while nothing changes (issue 26, items 3 and 9)."""

from __future__ import annotations

import time

from pendant.app import PendantApp
from pendant.connection import Connection
from pendant.embedded import TakingTurns
from pendant.widgets.cycle_times import CycleTimePanel

from pendant_helpers import press, wait_for
from test_pendant_pilot import SIZE, ready_to_move

SLOW = 0.22  # s every command takes on its way: with a refresh waiting for the one before, over the 0.25 s watchdog


class SlowLink:
    """A real session whose every command takes ``SLOW`` s on its way (the cabinet's answers
    under two CPU hogs and a test suite)."""

    def __init__(self, session) -> None:
        self._session = session

    def command(self, name, **args):
        time.sleep(SLOW)
        return self._session.command(name, **args)

    def events(self):
        return self._session.events()

    @property
    def closed(self) -> bool:
        return self._session.closed

    def close(self) -> None:
        self._session.close()


async def test_the_enabling_switch_stays_held_over_a_slow_link_and_is_released_when_the_pendant_stops(paced):
    controller, pacer = paced
    app = PendantApp(Connection(SlowLink(TakingTurns(controller.connect(), pacer)), description="slow link"))
    try:
        async with app.run_test(size=SIZE) as pilot:
            await ready_to_move(app, pilot)
            start = time.monotonic()
            while time.monotonic() - start < 3.0:     # three seconds held: not one release
                await pilot.pause(0.1)
                assert app.snapshot.enabling == "enabled" and app.enabling_held, \
                    (f"released after {time.monotonic() - start:.1f} s", [e.text for e in app.event_log][-4:],
                     [str(n.message) for n in app._notifications])
            assert not any("released by its watchdog" in e.text for e in app.event_log)
            app.connection.enabling.set(False)        # the pendant lets go: one release, after the refreshes in flight
            await wait_for(pilot, lambda: app.snapshot.enabling == "released", "the switch released")
    finally:
        app.connection.close()


async def test_an_idle_run_screen_does_not_redraw_its_cycle_time_panel(app, programs_dir):
    (programs_dir / "quick.prg").write_text("PROGRAM quick\n  WAIT 0.2s\n  SET DO[1]=ON\nEND\n\nPOINTS\n")
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        app.send("load_program", program="quick")
        await wait_for(pilot, lambda: app.snapshot.program == "quick", "quick loaded")
        await press(pilot, "f4", "r")
        await wait_for(pilot, lambda: app.snapshot.program_state == "done", "the run done")
        panel = app.screen.query_one(CycleTimePanel)
        await wait_for(pilot, lambda: panel.display, "the cycle-time panel")
        await pilot.pause(0.5)
        drawn = []
        panel.update = lambda *a, **k: drawn.append(a)   # count the drawings from here on
        shown_from = app.snapshot.time
        await wait_for(pilot, lambda: app.snapshot.time > shown_from + 1.0, "a second of states")
        assert drawn == [], f"redrawn {len(drawn)} times in a second with nothing changed"
