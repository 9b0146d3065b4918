"""The keep-alives hold on a slow link (a loaded desktop answered in 0.15-0.4 s), the controller
still releases the switch within its watchdog when the pendant stops, no full garbage
collection holds the interpreter lock while the switch is held, and an idle run screen does not
redraw its cycle-time panel while nothing changes (issue 26, items 3 and 9)."""

from __future__ import annotations

import gc
import threading
import time
import weakref

from pendant.app import PendantApp
from pendant.collector import Collector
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


class FreezingLink(SlowLink):
    """A real session that stops carrying commands once frozen, as a pendant whose process
    stopped (SIGSTOP, a hung UI): nothing it sends gets out, the controller's events still come."""

    def __init__(self, session) -> None:
        super().__init__(session)
        self.frozen = threading.Event()
        self.thawed = threading.Event()

    def command(self, name, **args):
        if self.frozen.is_set():
            self.thawed.wait(10.0)
            return {"ok": False, "error": "the pendant was stopped"}
        return self._session.command(name, **args)


async def test_the_controllers_watchdog_releases_the_switch_when_the_pendant_stops_sending(paced):
    """The keep-alive's robustness is the pendant's: when its refreshes stop, the controller's
    own 0.25 s watchdog releases the switch (its reason: watchdog), and the pendant says so."""
    controller, pacer = paced
    link = FreezingLink(TakingTurns(controller.connect(), pacer))
    app = PendantApp(Connection(link, description="freezing link"))
    try:
        async with app.run_test(size=SIZE) as pilot:
            await ready_to_move(app, pilot)
            assert app.snapshot.enabling == "enabled"
            link.frozen.set()
            await wait_for(pilot, lambda: app.snapshot.enabling == "released" and app.snapshot.enabling_reason == "watchdog",
                           "the controller's watchdog released the switch")
            await wait_for(pilot, lambda: not app.enabling_held, "the pendant let go too")
            assert controller.kernel.raw_state()["enabling"] == "released"
    finally:
        link.thawed.set()
        app.connection.close()


class Node:
    """An object in a reference cycle (only the cycle collector frees it)."""


def test_no_full_collection_runs_while_the_switch_is_held_and_the_deferred_freeze_runs_at_release():
    """A full collection holds the interpreter lock for as long as it traverses the app's
    objects (0.4-0.6 s under load, past the 0.25 s watchdog): while held, none runs by itself."""
    before = gc.get_threshold()
    gc.unfreeze()
    collector = Collector()
    try:
        collector.hold(True)
        assert gc.get_threshold()[2] >= 10**9 and gc.get_threshold()[:2] == before[:2]
        collector.freeze()                      # a screen was built while held: frozen later
        assert gc.get_freeze_count() == 0
        junk = Node()
        junk.me = junk                          # cyclic garbage made while held ...
        gone = weakref.ref(junk)
        del junk
        collector.hold(False)
        assert gc.get_threshold() == before
        assert gone() is None                   # ... collected at the release, not frozen
        assert gc.get_freeze_count() > 0        # what lives on is out of the collector's sight
    finally:
        gc.unfreeze()
        gc.set_threshold(*before)
