"""The pendant over the socket: the cabinet restarts, the pendant reconnects by itself."""

from __future__ import annotations

import socket

from controller.runtime.server import ControllerServer
from pendant.app import PendantApp
from pendant.embedded import PacedLockstep
from pendant.processes import attach

from pendant_helpers import make_controller, palette, press, visible_text, wait_for

SIZE = (120, 36)


class Cabinet:
    """A paced lockstep controller served on a socket, restartable on the same port."""

    def __init__(self, programs_dir, port: int = 0) -> None:
        self.controller = make_controller(programs_dir, "lockstep")
        self.pacer = PacedLockstep(self.controller)
        self.server = ControllerServer(self.controller, "127.0.0.1", port)
        self.port = self.server.port

    def stop(self) -> None:
        self.server.shutdown()
        try:  # wake the server's accept() so that its listening socket is really gone
            socket.create_connection(("127.0.0.1", self.port), timeout=1).close()
        except OSError:
            pass
        self.pacer.stop()
        self.controller.shutdown()


def notes(app) -> list[str]:
    return [str(n.message) for n in app._notifications]


async def test_the_pendant_reconnects_after_the_cabinet_restarts(programs_dir):
    cabinet = Cabinet(programs_dir)
    app = PendantApp(attach("127.0.0.1", cabinet.port))
    try:
        async with app.run_test(size=SIZE) as pilot:
            await wait_for(pilot, lambda: app.in_control and app.snapshot.connected and app.snapshot.time > 2.0, "control, 2 s of cabinet time")
            cabinet.stop()
            status = lambda: visible_text(app.screen.query_one("#status-text"))  # noqa: E731
            await wait_for(pilot, lambda: "RECONNECTING" in status(), "RECONNECTING in the status bar")
            app.clear_notifications()
            await press(pilot, "f10")
            await wait_for(pilot, lambda: any("servo_on" in n for n in notes(app)), "the refusal of F10")
            refusal = next(n for n in notes(app) if "servo_on" in n)
            assert refusal.count("servo_on") == 1 and "\n" not in refusal and "not connected" in refusal, refusal
            cabinet = Cabinet(programs_dir, cabinet.port)  # the cabinet is back, on the same port
            await wait_for(pilot, lambda: app.link == "connected" and app.snapshot.connected, "reconnected", timeout=30)
            assert not app.in_control
            await wait_for(pilot, lambda: "VIEW ONLY" in status(), "VIEW ONLY in the status bar")
            assert any("Ctrl+P → Take control" in n for n in notes(app)), notes(app)
            log = [e.text for e in app.event_log]
            assert any("restarted" in t for t in log) and any("RECONNECTING" in t for t in log), log
            await palette(pilot, "Take control")
            await wait_for(pilot, lambda: app.in_control, "control taken again")
            await press(pilot, "f10")
            await wait_for(pilot, lambda: app.snapshot.servo, "servo on over the new connection")
    finally:
        app.connection.close()
        cabinet.stop()
