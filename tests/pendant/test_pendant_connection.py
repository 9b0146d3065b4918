"""The pendant over the socket: the cabinet restarts, the pendant reconnects by itself."""

from __future__ import annotations

import socket
import threading

from controller.runtime.service.server import ControllerServer
from pendant.app import PendantApp
from pendant.embedded import PacedLockstep
from pendant.processes import attach

from pendant_helpers import make_controller, palette, press, visible_text, wait_for

SIZE = (120, 36)


class Cabinet:
    """A paced lockstep controller served on a socket."""

    def __init__(self, programs_dir) -> None:
        self.controller = make_controller(programs_dir, "lockstep")
        self.pacer = PacedLockstep(self.controller)
        self.server = ControllerServer(self.controller, "127.0.0.1", 0)
        self.port = self.server.port

    def stop(self) -> None:
        self.server.shutdown()
        self.pacer.stop()
        self.controller.shutdown()


class CabinetPort:
    """The cabinet's fixed address: forwards each connection to the cabinet behind it (or
    refuses it while there is none), so a cabinet can restart behind the same address."""

    def __init__(self) -> None:
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.port = self.listener.getsockname()[1]
        self.target: int | None = None
        self._pairs: list[tuple[socket.socket, socket.socket]] = []
        self._lock = threading.Lock()
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        while True:
            try:
                client, _ = self.listener.accept()
            except OSError:
                return
            if self.target is None:
                client.close()  # no cabinet: like a refused connection
                continue
            upstream = socket.create_connection(("127.0.0.1", self.target))
            with self._lock:
                self._pairs.append((client, upstream))
            for a, b in ((client, upstream), (upstream, client)):
                threading.Thread(target=self._pipe, args=(a, b), daemon=True).start()

    @staticmethod
    def _pipe(a: socket.socket, b: socket.socket) -> None:
        try:
            while data := a.recv(65536):
                b.sendall(data)
        except OSError:
            pass
        for sock in (a, b):
            try:
                sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass

    def cut(self) -> None:
        """The cabinet is gone: every connection through this port ends, new ones are refused."""
        self.target = None
        with self._lock:
            pairs, self._pairs = self._pairs, []
        for pair in pairs:
            for sock in pair:
                try:
                    sock.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass
                sock.close()

    def close(self) -> None:
        self.cut()
        self.listener.close()


def notes(app) -> list[str]:
    return [str(n.message) for n in app._notifications]


async def test_the_pendant_reconnects_after_the_cabinet_restarts(programs_dir):
    cabinet = Cabinet(programs_dir)
    port = CabinetPort()
    port.target = cabinet.port
    app = PendantApp(attach("127.0.0.1", port.port))
    try:
        async with app.run_test(size=SIZE) as pilot:
            await wait_for(pilot, lambda: app.in_control and app.snapshot.connected and app.snapshot.time > 2.0, "control, 2 s of cabinet time")
            port.cut()  # the cabinet dies ...
            cabinet.stop()
            status = lambda: visible_text(app.screen.query_one("#status-text"))  # noqa: E731
            await wait_for(pilot, lambda: "RECONNECTING" in status(), "RECONNECTING in the status bar")
            app.clear_notifications()
            await press(pilot, "f10")
            await wait_for(pilot, lambda: any("servo_on" in n for n in notes(app)), "the refusal of F10")
            refusal = next(n for n in notes(app) if "servo_on" in n)
            assert refusal.count("servo_on") == 1 and "\n" not in refusal and "not connected" in refusal, refusal
            cabinet = Cabinet(programs_dir)  # ... and is back, behind the same address
            port.target = cabinet.port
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
        port.close()
        cabinet.stop()
