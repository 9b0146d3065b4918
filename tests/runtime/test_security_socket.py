"""Attacks on the cabinet's socket, driven as an attacker would over loopback (issue 25):
idle sockets that used up the slots (6), replies that piled up by bytes (7), observers that
flooded the kernel (4) and a token no UTF-8 can carry (11). One lockstep cabinet for the module."""

from __future__ import annotations

import json
import os
import socket
import threading
import time

import pytest

from controller.runtime import VirtualController
from controller.runtime.service.admission import RequestRate
from controller.runtime.service.kernel_port import EventPublisher
from controller.runtime.service.outbox import SharedEncodings, Stall
from controller.runtime.service.urgency import make_urgent
from controller.runtime.wire import jsonrpc as wire
from controller.runtime.wire.jsonrpc import Reply
from controller.runtime.service.server import ControllerServer
from controller.runtime.wire.client import ControllerClient

from runtime_helpers import MOVES


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("programs")


@pytest.fixture(scope="module")
def cabinet(folder):
    (folder / "moves.prg").write_text(MOVES)
    (folder / "big.prg").write_text("PROGRAM big\n" + "  ; a comment of a big program\n" * 30_000 + "END\n")
    c = VirtualController(clock="lockstep", programs_dir=folder, channel=f"rt-sec-{os.getpid()}")
    yield c
    c.shutdown()


def line(rid, method, **params) -> bytes:
    return json.dumps({"jsonrpc": "2.0", "id": rid, "method": method, "params": params}).encode() + b"\n"


def replies(sock):
    """Each JSON message with an id (or an error without one) the server sends on ``sock``."""
    f = sock.makefile("rb")
    for raw in f:
        msg = json.loads(raw)
        if "id" in msg:
            yield msg


def test_idle_unauthenticated_sockets_neither_use_up_the_slots_nor_stay(cabinet):
    with ControllerServer(cabinet, "127.0.0.1", 0, token="secret", max_connections=4,
                          admission_timeout=0.5) as server:
        idle = [socket.create_connection((server.host, server.port), timeout=10) for _ in range(70)]
        try:
            with ControllerClient(server.host, server.port, token="secret") as pendant:
                assert pendant.command("take_control").ok, "the token holder got in past 70 idle sockets"
            # the idle ones are told why and closed: pushed out by newer ones, or timed out
            for sock in idle:
                msg = next(replies(sock))
                assert msg["error"]["code"] == -32002
                assert "admitted" in msg["error"]["message"] or "within 0.5 s" in msg["error"]["message"]
                assert sock.recv(1) == b"", "closed after saying so"
        finally:
            for sock in idle:
                sock.close()


def test_a_loopback_server_without_token_admits_on_the_first_request_only(cabinet):
    with ControllerServer(cabinet, "127.0.0.1", 0, max_connections=2, admission_timeout=0.5) as server:
        idle = [socket.create_connection((server.host, server.port), timeout=10) for _ in range(5)]
        try:
            with ControllerClient(server.host, server.port) as a, ControllerClient(server.host, server.port) as b:
                assert a.command("get_state").ok and b.command("get_state").ok
                third = socket.create_connection((server.host, server.port), timeout=10)
                msg = next(replies(third))
                assert "too many connections (at most 2)" in msg["error"]["message"]
                third.close()
            for sock in idle:
                assert "within 0.5 s" in next(replies(sock))["error"]["message"]
        finally:
            for sock in idle:
                sock.close()


def test_a_token_with_a_lone_surrogate_is_a_wrong_token_and_the_connection_stays(cabinet):
    with ControllerServer(cabinet, "127.0.0.1", 0, token="secret") as server:
        sock = socket.create_connection((server.host, server.port), timeout=10)
        try:
            sock.sendall(b'{"jsonrpc": "2.0", "id": 1, "method": "authenticate", "params": {"token": "\\ud800"}}\n'
                         + line(2, "authenticate", token="secret") + line(3, "get_state"))
            got = replies(sock)
            first = next(got)
            assert first["id"] == 1 and "wrong token" in first["error"]["message"]
            assert next(got)["result"]["session"] and "state" in next(got)["result"]
        finally:
            sock.close()


def test_error_replies_carry_the_window_not_the_whole_line(cabinet):
    """2 MB of one long bad line per error used to come back whole in every error (5.9 MB)."""
    long_line = "  MOVJ " + "X" * 9_000 + " VJ=10% FINE\n"
    text = "PROGRAM big\n" + long_line * 100 + "END\n"
    with ControllerServer(cabinet, "127.0.0.1", 0) as server, \
            ControllerClient(server.host, server.port) as client:
        reply = client.command("check_program", text=text)
        assert reply.ok and reply.data["errors"]
        size = len(json.dumps(reply.data))
        assert size < 100 * 1000, f"{size} bytes of errors for {len(text)} bytes of text"
        first = next(e for e in reply.data["errors"] if e["line"] == 2)
        assert first["column"] == 8 and len(first["source_line"]) <= 110
        assert first["source_line"][first["caret"] - 1:].startswith("XXX"), "the caret under the error"


def test_replies_are_limited_by_bytes_so_unread_big_replies_cannot_grow_the_server(cabinet):
    with ControllerServer(cabinet, "127.0.0.1", 0, max_queued_reply_bytes=1_000_000) as server:
        sock = socket.create_connection((server.host, server.port), timeout=10)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        try:
            sock.sendall(line(0, "get_state") + line(1, "read_program", program="big") * 20)   # 0.9 MB each
            with ControllerClient(server.host, server.port) as other:
                for _ in range(200):
                    if server.connections == 1:
                        break
                    other.command("get_state")
                assert server.connections == 1, "the one that does not read was disconnected"
                assert other.command("get_state").ok
        finally:
            sock.close()


def test_a_flooding_observer_waits_for_its_budget_and_the_controlling_session_does_not(cabinet):
    with ControllerServer(cabinet, "127.0.0.1", 0, observer_rate=0.001, observer_burst=3) as server:
        flood = socket.create_connection((server.host, server.port), timeout=10)
        try:
            flood.sendall(b"".join(line(i, "get_statistics") for i in range(1, 11)))
            got = replies(flood)
            assert [next(got)["id"] for _ in range(3)] == [1, 2, 3]
            with ControllerClient(server.host, server.port) as pendant:
                assert pendant.command("take_control").ok
                for _ in range(20):                  # well past the observers' budget
                    assert pendant.command("estop", pressed=False).ok
                assert pendant.command("get_statistics").data["cycles"] >= 0
            flood.settimeout(0.3)
            with pytest.raises(TimeoutError):
                next(got)                            # the 4th waits for the bucket to refill
        finally:
            flood.close()


def test_the_request_budget_refills_at_its_rate():
    now = [0.0]
    rate = RequestRate(rate=10.0, burst=2, clock=lambda: now[0])
    assert [rate.delay(), rate.delay()] == [0.0, 0.0]
    assert rate.delay() == pytest.approx(0.1)
    now[0] += 1.0
    assert rate.delay() == 0.0


def test_a_connection_is_behind_only_while_its_client_takes_nothing_or_its_replies_pile_up():
    now = [0.0]
    stall = Stall(timeout=3.0, high_water=1000, clock=lambda: now[0])
    taken = 0
    for _ in range(100):                 # a slow reader: a byte now and then, for 100 s
        now[0] += 1.0
        taken += 1
        assert stall.check(True, taken, 500) is None
    for _ in range(4):                   # it stops reading: behind from the first look, not yet for 3 s
        now[0] += 1.0
        assert stall.check(True, taken, 500) is None
    now[0] += 1.0
    assert stall.check(True, taken, 500) == pytest.approx(4.0)
    assert stall.check(False, taken, 0) is None          # nothing waits for it: never behind
    now[0] += 10.0
    assert stall.check(False, taken, 0) is None
    lates = []
    for _ in range(5):                   # it reads a little while megabytes of replies pile up
        now[0] += 1.0
        taken += 1
        lates.append(stall.check(True, taken, 5000))
    assert lates == [None, None, None, None, pytest.approx(4.0)]


def _sched(port: int, role: str) -> int:
    """The scheduling policy of the server's ``role`` thread ("read" or "write") of the
    connection from local ``port``."""
    thread = next(t for t in threading.enumerate() if t.name == f"api-{role}-{port}")
    return os.sched_getscheduler(thread.native_id)


def test_the_estop_path_runs_ahead_of_other_load_and_no_observer_command_does(cabinet):
    """Observers flooding the server took the controlling session's E-stop round trip from
    8-26 ms to 128-821 ms: its threads waited for a core behind everything else."""
    if not make_urgent(None, True):
        pytest.skip("the OS grants no SCHED_FIFO here")
    make_urgent(None, False)

    files = {}

    def ask(sock, method, **params):
        sock.sendall(wire.encode_request(1, method, params))
        lines = files.setdefault(sock, sock.makefile("rb"))
        while "id" not in (msg := json.loads(lines.readline())):
            pass                                      # (an event)
        return msg

    with ControllerServer(cabinet, "127.0.0.1", 0) as server, \
            socket.create_connection((server.host, server.port), timeout=10) as op, \
            socket.create_connection((server.host, server.port), timeout=10) as observer:
        mine, theirs = op.getsockname()[1], observer.getsockname()[1]
        assert "result" in ask(op, "take_control") and "result" in ask(observer, "get_state")
        assert _sched(mine, "read") == os.SCHED_FIFO and _sched(mine, "write") == os.SCHED_FIFO
        assert _sched(theirs, "read") == os.SCHED_OTHER, "an observer's reader never runs ahead"
        assert "result" in ask(op, "release_control")
        assert _sched(mine, "read") == os.SCHED_OTHER


def test_kernel_events_go_out_from_their_own_thread_states_coalesced_and_nothing_but_frames_dropped():
    """The kernel port's reader used to render and fan out every state itself, so an E-stop's
    reply behind a state waited for 60 connections' deliveries."""
    got, gate, inside = [], threading.Event(), threading.Event()

    def deliver(kind, data):
        inside.set()
        gate.wait(10)
        got.append((kind, data))
        if kind == "log" and data == "bad":
            raise RuntimeError("a handler's bug")

    events = EventPublisher(deliver, limit=4)
    try:
        events.put("log", "first")                      # taken at once: the thread waits in deliver
        assert inside.wait(10)
        for _ in range(5):
            events.put("state")
        for i in range(10):
            events.put("frames", i)
        events.put("log", "bad")
        events.put("need_steps", {"run": 1})
        events.put("state")
        gate.set()
        deadline = time.monotonic() + 10
        while len(got) < 8 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert [k for k, _ in got] == ["log", "state", "frames", "frames", "frames", "log", "need_steps", "state"]
        assert got[6] == ("need_steps", {"run": 1}) and "a handler's bug" in events.last_error
    finally:
        events.close()


def test_a_shared_result_is_the_same_bytes_as_its_own_encoding():
    data = {"state": "idle", "joints": [0.5, -1e-7, 3.0], "alarms": [{"text": "é \\ \""}], "n": None}
    for rid in (1, "seven", None, 2**31):
        assert wire.encode_reply_with(rid, wire.encode_result(data)) == wire.encode_reply(rid, Reply.success(data))
    shared = SharedEncodings()
    first = shared.reply(1, Reply.success(data), shared=True)
    assert shared.reply(2, Reply.success(data), shared=True) == first.replace(b'"id":1', b'"id":2')


def test_a_tools_yaml_of_nested_brackets_is_an_error_at_its_place_for_every_program_command(cabinet, folder):
    """4 kB of ``[[[[`` in tools.yaml used to raise RecursionError (-32603 "bug") from list_tools,
    check_program, load_program and a jog with a tool."""
    table = folder / "tools.yaml"
    table.write_text("tools:\n  gripper: " + "[" * 2000 + "]" * 2000 + "\n")
    try:
        with ControllerServer(cabinet, "127.0.0.1", 0) as server, \
                ControllerClient(server.host, server.port) as client:
            assert client.command("take_control").ok
            for name, args in (("list_tools", {}), ("check_program", {"program": "moves"}),
                               ("load_program", {"program": "moves"}),
                               ("jog", {"frame": "world", "axis": "x", "direction": 1, "tool": "gripper"})):
                reply = client.command(name, **args)
                text = reply.error if not reply.ok else json.dumps(reply.data)
                assert reply.code != -32603, f"{name}: {text}"
                if name in ("check_program", "load_program"):
                    assert reply.ok, "a program that names no tool does not need the table"
                    continue
                where = "tools.yaml:2:" in text or ('tools.yaml", "line": 2' in text)
                assert where and "nested deeper than 16" in text, f"{name}: {text[:300]}"
    finally:
        table.unlink()


def test_an_existing_token_file_others_can_read_is_warned_about(tmp_path, capsys):
    import argparse

    from controller.runtime.service.cabinet_cli import _serve_token

    path = tmp_path / "token"
    path.write_text("s3cret\n")
    path.chmod(0o666)
    args = argparse.Namespace(token=None, token_file=str(path), host="127.0.0.1")
    assert _serve_token(args) == "s3cret"
    err = capsys.readouterr().err
    assert "readable by others (mode 0666)" in err and f"chmod 600 {path}" in err
    path.chmod(0o600)
    _serve_token(args)
    assert "readable by others" not in capsys.readouterr().err
