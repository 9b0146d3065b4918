"""Hostile and careless input at the cabinet's edges: the API, names, saves, and a third node on
the bus. Each test is one way an attacker or a careless client broke the cabinet before."""

from __future__ import annotations

import json
import math
import os
import socket

import canopen
import numpy as np
import pytest

from controller.fieldbus import EDS_PATH
from controller.runtime import VirtualController
from controller.runtime.service.server import ControllerServer
from controller.runtime.kernel.states import State

from runtime_helpers import LockstepDriver, Operator


def raw_lines(server):
    sock = socket.create_connection((server.host, server.port), timeout=10)
    f = sock.makefile("rwb")

    def ask(line: bytes) -> dict:
        f.write(line + b"\n")
        f.flush()
        while True:
            msg = json.loads(f.readline())
            if "id" in msg:
                return msg
    return sock, ask


@pytest.fixture
def served(cabinet):
    server = ControllerServer(cabinet, "127.0.0.1", 0)
    yield cabinet, server
    server.shutdown()


# --- 1 and 6: numbers and JSON that used to reach the motion or close the connection ------------

@pytest.mark.parametrize("line", [
    b'{"jsonrpc": "2.0", "id": 1, "method": "set_override", "params": {"percent": NaN}}',
    b'{"jsonrpc": "2.0", "id": 1, "method": "set_override", "params": {"percent": Infinity}}',
    b'{"jsonrpc": "2.0", "id": 1, "method": "set_override", "params": {"percent": 1e400}}',
    b'{"jsonrpc": "2.0", "id": 1, "method": "jog", "params": {"frame": "joint", "axis": 1, "direction": 1, "speed": NaN}}',
    b'{"jsonrpc": "2.0", "id": 1, "method": "jog", "params": {"frame": "joint", "axis": 1, "direction": 1, '
    b'"mode": "incremental", "step": NaN}}',
    b'{"jsonrpc": "2.0", "id": NaN, "method": "get_state"}',
    b'{"jsonrpc": "2.0", "id": Infinity, "method": "get_state"}',
    b'{"jsonrpc": "2.0", "id": 1e400, "method": "get_state"}',
    b'{"jsonrpc": "2.0", "id": ' + b"7" * 5000 + b', "method": "get_state"}',
    b'{"jsonrpc": "2.0", "id": 1, "method": "get_state", "params": ' + b"[" * 100_000 + b"]" * 100_000 + b"}",
])
def test_bad_numbers_and_json_are_refused_and_the_connection_stays(served, line):
    cabinet, server = served
    sock, ask = raw_lines(server)
    try:
        assert ask(b'{"jsonrpc": "2.0", "id": 5, "method": "take_control"}')["result"]
        reply = ask(line)
        assert "error" in reply and reply["error"]["message"], reply
        after = ask(b'{"jsonrpc": "2.0", "id": 6, "method": "get_state"}')
        assert after["id"] == 6 and after["result"]["override"] == 100.0
        assert cabinet.kernel.override == 1.0 and math.isfinite(cabinet.kernel.override)
    finally:
        sock.close()


# --- 4 and 5: names and saves -------------------------------------------------------------------

@pytest.mark.parametrize("name", ["evil\n", "P1\n", "x" * 254, "../moves", "a b", ""])
def test_names_fullmatch_one_pattern_with_a_limit(op, cabinet, programs, name):
    op.ready(mode="T2", enabling=False)
    for cmd, args in (("save_program", {"program": name, "text": "PROGRAM x\nEND\n"}),
                      ("teach", {"program": "moves", "point": name}),
                      ("load_program", {"program": name})):
        reply = op.cmd(cmd, **args)
        assert not reply.ok and "bug" not in reply.error, (cmd, reply.error)
    assert sorted(p.name for p in programs.iterdir()) == ["fast.prg", "moves.prg", "waits.prg"]
    assert all("\n" not in n for n in op.ok("list_programs")["programs"])


def test_a_save_whose_check_fails_inside_writes_nothing(op, programs, monkeypatch):
    import controller.runtime.service.program_desk as service

    def broken(*args, **kwargs):
        raise RuntimeError("checker exploded")

    monkeypatch.setattr(service, "check_text", broken)
    reply = op.cmd("save_program", program="newone", text="PROGRAM newone\nEND\n")
    assert not reply.ok and "checker exploded" in reply.error
    assert not (programs / "newone.prg").exists(), "nothing is saved when checking fails"


def test_a_long_operator_chain_is_saved_and_checked_not_a_bug(op, programs):
    text = "PROGRAM chain\n  VAR X = " + " + ".join(["1"] * 1200) + "\nEND\n"
    reply = op.cmd("save_program", program="chain", text=text)
    assert reply.ok, reply.error
    assert (programs / "chain.prg").read_text() == text


# --- 12 and 13: a third node on the cell's bus ---------------------------------------------------



@pytest.fixture
def third_node(cabinet):
    network = canopen.Network()
    network.connect(interface="virtual", channel=cabinet.channel)
    yield network
    network.disconnect()


def _running(op, cabinet):
    op.ready("AUTO", enabling=False)
    op.ok("load_program", program="moves")
    op.ok("run")
    op.advance(0.6)
    assert op.state() == State.RUNNING


def _max_step(cabinet):
    rec = cabinet.kernel.observation.recorder.arrays()
    return np.max(np.abs(np.diff(rec["target"], axis=0)), axis=0) / cabinet.period


def test_a_third_node_remapping_a_drive_stops_the_cell_with_an_alarm(op, cabinet, third_node):
    _running(op, cabinet)
    cabinet.kernel.observation.recorder.start()
    node = third_node.add_node(3, str(EDS_PATH))
    node.sdo.RESPONSE_TIMEOUT = 2.0
    driver = LockstepDriver(op)
    try:
        for index, sub, value in ((0x1400, 1, 0x80000203), (0x1600, 0, 0), (0x1600, 1, 0x607A0020),
                                  (0x1600, 0, 1)):
            try:
                node.sdo[index][sub].raw = value
            except canopen.SdoAbortedError:
                pass                               # a drive may refuse a remap while operational
    finally:
        driver.close()
    op.until(lambda: np.abs(cabinet.kernel.feedback.velocity[cabinet.kernel.feedback.fresh]).max() < 1e-6, 3.0)
    snap = op.ok("get_state")
    assert snap["state"] == "fault"
    assert any(a["code"] == "0xFF22" and a["axis"] == 3 for a in snap["alarms"]), snap["alarms"]
    assert cabinet.kernel.supervisor.program_state == "interrupted"
    assert np.all(_max_step(cabinet) <= cabinet.robot.limits.velocity * 1.1 + 1e-6)


def test_a_third_node_switching_a_drive_off_and_on_is_never_silently_re_enabled(op, cabinet, third_node):
    _running(op, cabinet)
    cabinet.kernel.observation.recorder.start()
    node = third_node.add_node(5, str(EDS_PATH))
    node.sdo.RESPONSE_TIMEOUT = 2.0
    driver = LockstepDriver(op)
    try:
        node.sdo[0x6040].raw = 0x0006            # shutdown
        node.sdo[0x6040].raw = 0x000F            # and on again
    finally:
        driver.close()
    op.advance(1.0)
    snap = op.ok("get_state")
    assert snap["state"] == "fault"
    codes = {(a["code"], a["axis"]) for a in snap["alarms"]}
    assert ("0xFF22", 5) in codes, snap["alarms"]
    assert snap["drives"][4]["state"] != "OPERATION_ENABLED", "the master did not enable it again"
    assert np.all(_max_step(cabinet) <= cabinet.robot.limits.velocity * 1.1 + 1e-6), "no catch-up jump"
    assert np.abs(cabinet.kernel.feedback.velocity).max() < 1e-6
