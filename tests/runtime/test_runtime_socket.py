"""The loopback socket API: two clients, control handover, bad requests, losing the pendant.

The cabinet runs in lockstep, advanced by a thread of the test, so simulated time moves on its
own while the clients talk to it; every wait polls a condition with a bounded timeout.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from controller.runtime.wire.client import ControllerClient
from controller.runtime import VirtualController
from controller.runtime.service.server import ControllerServer
from controller.runtime.kernel.states import State


def poll(predicate, timeout=5.0, interval=0.002):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return bool(predicate())


class Driver:
    """Advances a lockstep cabinet from a thread, a period at a time."""

    def __init__(self, cabinet):
        self.cabinet = cabinet
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while not self.stop.is_set():
            self.cabinet.advance(self.cabinet.period)
            time.sleep(0.0005)

    def close(self):
        self.stop.set()
        self.thread.join(5)


@pytest.fixture
def served(programs):
    cabinet = VirtualController(clock="lockstep", programs_dir=programs, channel=f"rt-sock-{os.getpid()}-{id(programs)}")
    driver = Driver(cabinet)
    server = ControllerServer(cabinet, "127.0.0.1", 0)
    yield cabinet, server
    server.shutdown()
    driver.close()
    cabinet.shutdown()


def connect(server):
    return ControllerClient(server.host, server.port, timeout=10.0)


def state_of(client):
    return client.command("get_state").data["state"]


def test_two_clients_one_controls_both_observe(served):
    cabinet, server = served
    with connect(server) as a, connect(server) as b:
        assert poll(lambda: server.connections == 2)
        assert a.command("take_control").ok
        reply = b.command("servo_on")
        assert not reply.ok and "needs control" in reply.error
        assert a.command("servo_on").ok
        assert b.command("get_state").data["state"] == "idle"
        # both receive state events
        for client in (a, b):
            assert poll(lambda c=client: not c.events().empty())
            event = client.events().get(timeout=2)
            assert event.kind in ("state", "log", "alarm")
        got = []
        assert poll(lambda: (got.append(b.events().get(timeout=1)) or got[-1].kind == "state"), 5)
        assert {"joints", "pose", "bus", "drives"} <= set(got[-1].data)


def test_control_handover(served):
    cabinet, server = served
    with connect(server) as a, connect(server) as b:
        assert a.command("take_control").ok
        reply = b.command("take_control")
        assert not reply.ok and "force=true" in reply.error
        assert b.command("take_control", force=True).ok
        assert not a.command("set_input", index=1, value=True).ok
        assert b.command("set_input", index=1, value=True).ok
        assert not a.command("release_control").ok
        assert b.command("release_control").ok
        assert a.command("take_control").ok


def test_malformed_unknown_and_unauthorised_requests_change_nothing(served):
    cabinet, server = served
    with connect(server) as a, connect(server) as observer:
        assert a.command("take_control").ok
        assert a.command("servo_on").ok
        before = a.command("get_state").data
        raw = socket.create_connection((server.host, server.port), timeout=5)
        f = raw.makefile("rwb")

        def ask(line: bytes) -> dict:
            """Send one line; the JSON-RPC reply as {id, ok, data | error}."""
            f.write(line + b"\n")
            f.flush()
            while True:
                msg = json.loads(f.readline())
                if "id" not in msg:
                    continue       # an event (a notification)
                assert msg["jsonrpc"] == "2.0"
                if "error" in msg:
                    return {"id": msg["id"], "ok": False, "error": msg["error"]["message"]}
                return {"id": msg["id"], "ok": True, "data": msg["result"]}

        reply = ask(b'{"jsonrpc": "2.0", "id": 1, "method": "jog", "params": {"frame": "joint"')
        assert reply["ok"] is False and "malformed JSON" in reply["error"] and reply["id"] is None
        reply = ask(b'\xff\xfe')
        assert reply["ok"] is False and "UTF-8" in reply["error"]
        reply = ask(b'"just a string"')
        assert reply["ok"] is False and "JSON object" in reply["error"]
        reply = ask(b'{"jsonrpc": "2.0", "id": 2, "method": "teleport", "params": {}}')
        assert reply == {"id": 2, "ok": False, "error": reply["error"]} and "unknown command" in reply["error"]
        reply = ask(b'{"jsonrpc": "2.0", "id": 3, "method": "servo_off"}')
        assert reply["ok"] is False and "needs control" in reply["error"]
        reply = ask(b'{"jsonrpc": "2.0", "id": 4, "method": "estop", "params": {"pressed": "yes"}}')
        assert reply["ok"] is False and "must be bool" in reply["error"]
        reply = ask(b'{"jsonrpc": "2.0", "id": 5, "method": "get_state", "params": {}}')
        assert reply["ok"] is True and reply["data"]["state"] == "idle"
        assert not observer.command("jog", frame="joint", axis=1, direction=1).ok
        assert a.command("get_state").ok
        raw.close()
        after = a.command("get_state").data
        assert after["state"] == "idle" and after["servo"] and not after["estop"]
        np.testing.assert_allclose(after["joints"], before["joints"], atol=1e-4)
        assert cabinet.loop_error is None


def test_losing_the_controlling_client_stops_motion(served):
    cabinet, server = served
    pendant = connect(server)
    assert pendant.command("take_control").ok
    for name, args in (("servo_on", {}), ("set_mode", {"mode": "AUTO"}), ("load_program", {"program": "moves"}),
                       ("run", {})):
        assert pendant.command(name, **args).ok, name
    assert poll(lambda: np.abs(cabinet.kernel.feedback.velocity).max() > 0.05, 10)
    pendant.close()                                    # the cable is pulled
    assert poll(lambda: cabinet.kernel.machine.state == State.HELD, 5)
    assert poll(lambda: np.abs(cabinet.kernel.feedback.velocity).max() < 1e-6, 10)
    with connect(server) as other:
        snap = other.command("get_state").data
        assert snap["state"] == "held" and snap["control"] is None
        assert any(a["code"] == "0xFF07" for a in snap["alarms"])
        assert other.command("take_control").ok
        assert other.command("stop").ok


def test_events_and_frame_monitor_per_session(served):
    cabinet, server = served
    with connect(server) as a, connect(server) as b:
        assert a.command("monitor_frames", on=True).ok

        def saw_frames(client):
            while not client.events().empty():
                e = client.events().get_nowait()
                if e.kind == "frames" and e.data["frames"]:
                    return e.data["frames"]
            return None

        frames = []
        assert poll(lambda: bool(frames.append(saw_frames(a)) or frames[-1]), 5)
        f = frames[-1][0]
        assert set(f) == {"t", "id", "data", "dir"} and f["dir"] in ("rx", "tx")
        # b did not ask for frames: the same publications that brought a its frames brought b none
        assert all(e.kind != "frames" for e in list(b.events().queue))


@pytest.mark.slow
def test_controller_serve_runs_the_cabinet_in_its_own_process(programs, tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "controller", "serve", "--port", "0",
                             "--programs", str(programs)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        line = proc.stdout.readline()
        assert "listening on 127.0.0.1:" in line, line + proc.stderr.read()
        port = int(line.split("127.0.0.1:")[1].split()[0])
        with ControllerClient("127.0.0.1", port) as client:
            assert client.command("take_control").ok
            assert client.command("servo_on").ok
            assert client.command("get_state").data["state"] == "idle"
            bad = client.command("set_mode", mode="FAST")
            assert not bad.ok and "must be one of" in bad.error
            assert poll(lambda: any(e.kind == "state" for e in list(client.events().queue)), 5)
            # a program end to end on the realtime clock (planned in the cabinet's planning process)
            for name, args in (("set_mode", {"mode": "AUTO"}), ("load_program", {"program": "moves"}),
                               ("run", {})):
                reply = client.command(name, **args)
                assert reply.ok, f"{name}: {reply.error}"
            assert poll(lambda: client.command("get_state").data["state"] != "running", 30, interval=0.05)
            snap = client.command("get_state").data
            assert snap["program_state"] == "done", snap["alarms"]
            assert snap["outputs"][1]
    finally:
        proc.terminate()
        out, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert "stopped" in out


def test_off_loopback_needs_a_token_and_a_token_guards_every_command(programs, tmp_path):
    from controller.errors import ConnectionLost, ControllerError
    from controller.runtime.wire.tokens import load_or_create_token

    cabinet = VirtualController(clock="lockstep", programs_dir=programs, channel=f"rt-tok-{os.getpid()}")
    try:
        with pytest.raises(ControllerError, match="not loopback"):
            ControllerServer(cabinet, "0.0.0.0", 0)          # refused before anything listens
        token, created = load_or_create_token(tmp_path / "token")
        assert created and (tmp_path / "token").stat().st_mode & 0o077 == 0, "owner-only"
        assert load_or_create_token(tmp_path / "token") == (token, False)
        with ControllerServer(cabinet, "127.0.0.1", 0, token=token) as server:
            with ControllerClient(server.host, server.port) as anonymous:
                reply = anonymous.command("get_state")
                assert not reply.ok and "needs a token" in reply.error
            with pytest.raises(ConnectionLost, match="refused the token"):
                ControllerClient(server.host, server.port, token="wrong")
            with ControllerClient(server.host, server.port, token=token) as client:
                assert client.command("take_control").ok and client.command("get_state").ok
    finally:
        cabinet.shutdown()


def test_a_client_that_never_reads_is_disconnected_and_the_server_stays_small(served):
    cabinet, server = served
    raw = socket.create_connection((server.host, server.port), timeout=5)
    raw.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    line = b'{"jsonrpc": "2.0", "id": 1, "method": "get_state"}\n' * 200
    try:
        for _ in range(200):
            raw.sendall(line)
    except OSError:
        pass                                       # the server closed it: that is the point
    assert poll(lambda: server.connections == 0, 10), "the flooding client was disconnected"
    with connect(server) as other:                 # everybody else is still served
        assert other.command("get_state").ok
    raw.close()


def test_connections_are_limited(programs):
    cabinet = VirtualController(clock="lockstep", programs_dir=programs, channel=f"rt-lim-{os.getpid()}")
    try:
        with ControllerServer(cabinet, "127.0.0.1", 0, max_connections=3) as server:
            held = [connect(server) for _ in range(3)]
            assert poll(lambda: server.connections == 3)
            extra = socket.create_connection((server.host, server.port), timeout=5)
            msg = json.loads(extra.makefile("rb").readline())
            assert msg["error"]["code"] == -32002 and "too many connections" in msg["error"]["message"]
            extra.close()
            for c in held:
                c.close()
    finally:
        cabinet.shutdown()
