"""Attacks from a third node on the cell's bus (issue 25), driven as an attacker would: a
``canopen.Network`` on the same virtual channel as a lockstep cabinet."""

from __future__ import annotations

import json
import os

import canopen
import numpy as np
import pytest

from controller.bus.supervision import FEEDBACK_LOST_CYCLES
from controller.fieldbus import EDS_PATH
from controller.runtime import VirtualController
from controller.runtime.kernel.states import State

from runtime_helpers import LockstepDriver, Operator


@pytest.fixture
def third_node(cabinet):
    network = canopen.Network()
    network.connect(interface="virtual", channel=cabinet.channel)
    yield network
    network.disconnect()


def codes(op) -> set:
    """(code, axis) of the active alarms."""
    return {(a["code"], a["axis"]) for a in op.ok("get_state")["alarms"] if a["active"]}


def test_harmless_frames_of_a_third_node_on_an_unused_id_break_nothing(op, cabinet, third_node):
    """1 kHz frames on 0x123 gave 0x8700 on all six axes after 0.42 s: the lockstep counters took
    a foreign frame as one of the drives'."""
    op.ready("T2")
    q0 = cabinet.kernel.feedback.position.copy()
    for _ in range(250):                                   # 1 s at 4 ms, four frames a cycle
        for k in range(4):
            third_node.send_message(0x123, bytes([k]) * 8)
        op.advance(cabinet.period)
    assert codes(op) == set() and op.state() == State.IDLE
    assert cabinet.kernel.feedback.fresh.all()
    assert np.abs(cabinet.kernel.feedback.position - q0).max() < 1e-3


@pytest.mark.parametrize("command", [0x02, 0x80, 0x81])
def test_a_foreign_nmt_change_is_an_alarm_and_reset_brings_the_bus_back(op, cabinet, third_node, command):
    """After a foreign NMT stop, pre-operational or reset, ``reset`` failed ("axis N stuck in
    OPERATION ENABLED on the way to...") because the master never sent NMT start again."""
    op.ready("T2")
    third_node.nmt.send_command(command)          # to every node
    op.advance(0.2)
    assert op.state() == State.FAULT
    assert {("0xFF23", axis) for axis in range(1, 7)} <= codes(op)
    op.release()
    op.ok("reset")
    op.ready("T2")
    assert op.state() == State.IDLE and codes(op) == set()
    op.ok("jog", frame="joint", axis=2, direction=1, mode="incremental", step=1.0)
    q0 = cabinet.kernel.feedback.position.copy()
    op.advance(1.0)
    assert np.degrees(cabinet.kernel.feedback.position[1] - q0[1]) == pytest.approx(1.0, abs=0.05), "it moves again"


def test_nmt_stop_then_start_10_ms_later_is_an_alarm(op, cabinet, third_node):
    op.ready("T2")
    node = third_node.add_node(4, str(EDS_PATH))
    node.nmt.send_command(0x02)
    op.advance(0.012)
    node.nmt.send_command(0x01)
    op.advance(0.2)
    assert ("0xFF23", 4) in codes(op) and op.state() == State.FAULT




SPIN = """\
PROGRAM spin
  MOVJ HOME VJ=50% FINE
  MOVJ FAR VJ=100% FINE
END
POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  FAR = JOINT(0, 0, 0, -230, 30, 0)
"""


def spin_j4(op, cabinet, programs) -> None:
    """Run ``spin`` in AUTO until J4 turns fast (over 200 deg/s) past -40 deg."""
    (programs / "spin.prg").write_text(SPIN)
    op.ready("AUTO", enabling=False)
    op.ok("load_program", program="spin")
    op.ok("run")
    op.until(lambda: cabinet.kernel.feedback.position[3] < np.radians(-40), 10.0)
    assert np.degrees(abs(cabinet.kernel.feedback.velocity[3])) > 200, "J4 runs fast"


def test_a_foreign_quick_stop_deceleration_does_not_turn_the_stop_into_a_runaway(op, cabinet, programs):
    """A slow 0x6085 written to all six drives: the cabinet raised 0xFF22 and stopped with the
    drives' own quick-stop ramp, which no longer slowed down in time (with 1 inc/s², J4 went
    from -90° to -341° in 4 s). The master's own ramp stops it.
    The third node stamps its frames 0 (python-can keeps a sender's stamps): so its frames never
    moved the cabinet's simulated time even before item 5's fix, and only the stop is tested."""
    third_node = canopen.Network()
    third_node.connect(interface="virtual", channel=cabinet.channel, preserve_timestamps=True)
    spin_j4(op, cabinet, programs)
    q4 = cabinet.kernel.feedback.position[3]
    nodes = [third_node.add_node(n, str(EDS_PATH)) for n in (4, 1, 2, 3, 5, 6)]   # the fast one first
    driver = LockstepDriver(op, step=0.008, pause=0.0005)
    try:
        for node in nodes:
            node.sdo.RESPONSE_TIMEOUT = 2.0
            node.sdo[0x6085].raw = node.sdo[0x6085].raw // 9   # slow, yet above what drives refuse
    finally:
        driver.close()
        third_node.disconnect()
    assert ("0xFF22", 4) in codes(op) and op.state() == State.FAULT
    op.advance(1.5)
    lim = cabinet.robot.limits
    q = cabinet.kernel.feedback.position
    assert np.all(q >= lim.lower - 1e-3) and np.all(q <= lim.upper + 1e-3), np.degrees(q)
    travel = np.degrees(q4 - q[3])    # the master's ramp (3200 deg/s²) from 300 deg/s: some 15 deg
    assert travel < 45, f"J4 ran {travel:.0f} deg after the write (the drive's slow ramp: 140 deg)"
    assert np.abs(cabinet.kernel.feedback.velocity).max() < 1e-3, ("every axis stands", codes(op))


def test_a_drive_refuses_a_quick_stop_that_cannot_stop_and_a_period_that_breaks_the_model(op, cabinet, third_node):
    """0x6085 = 1 inc/s² was accepted (a stop that never ends); 0x60C2:2 = 127 set the simulated
    period to 4e127 s and the true positions became NaN."""
    op.ready("T2")
    node = third_node.add_node(2, str(EDS_PATH))
    node.sdo.RESPONSE_TIMEOUT = 2.0
    driver = LockstepDriver(op, step=0.008, pause=0.0005)
    aborts = {}
    try:
        for index, sub, value in ((0x6085, 0, 1), (0x60C2, 2, 127)):
            with pytest.raises(canopen.SdoAbortedError) as refused:
                (node.sdo[index][sub] if sub else node.sdo[index]).raw = value
            aborts[index] = refused.value.code
    finally:
        driver.close()
    assert aborts == {0x6085: 0x06090032, 0x60C2: 0x06090031}    # value too low / too high
    op.advance(0.2)
    assert np.isfinite(cabinet.kernel.feedback.position).all() and cabinet.kernel.feedback.fresh.all()


def test_parameters_a_third_node_stored_do_not_carry_over_into_the_next_cabinet(programs, tmp_path):
    """A saved 0x2011 = 1 let the next cabinet start and then fault with 0x8611 on J1 (and the
    standalone drives and the cabinet shared one folder)."""
    from controller.drives.storage import cabinet_dir, default_dir
    from controller.runtime import VirtualController

    assert cabinet_dir() != default_dir()
    options = {"parameter_dir": tmp_path / "drives"}
    first = VirtualController(clock="lockstep", programs_dir=programs, drive_options=options,
                              channel=f"rt-store-{os.getpid()}-1")
    try:
        op = Operator(first)
        network = canopen.Network()
        network.connect(interface="virtual", channel=first.channel, preserve_timestamps=True)
        node = network.add_node(1, str(EDS_PATH))
        node.sdo.RESPONSE_TIMEOUT = 2.0
        driver = LockstepDriver(op, step=0.008, pause=0.0005)
        try:
            node.sdo[0x2011].raw = 1
            node.sdo[0x1010][1].raw = int.from_bytes(b"save", "little")
        finally:
            driver.close()
            network.disconnect()
    finally:
        first.shutdown()
    assert list((tmp_path / "drives").glob("node-1.json")), "the drive stored them"
    second = VirtualController(clock="lockstep", programs_dir=programs, drive_options=options,
                               channel=f"rt-store-{os.getpid()}-2")
    try:
        op = Operator(second)
        op.ready("T2")
        op.ok("jog", frame="joint", axis=1, direction=1, mode="incremental", step=2.0)
        op.advance(1.0)
        assert codes(op) == {("0xFF0C", 1)} and op.state() == State.IDLE   # a warning: what was stored
        said = next(a["text"] for a in op.ok("get_state")["alarms"] if a["code"] == "0xFF0C")
        assert "node-1.json" in said and "0x2011:0" in said and "restored the factory values" in said
        assert np.degrees(second.kernel.feedback.position[0]) == pytest.approx(2.0, abs=0.05)
    finally:
        second.shutdown()


def test_a_bad_pdo_map_on_one_node_affects_no_other_and_reset_recovers(op, cabinet, third_node):
    """Mapping to 0xFFFF, a count of 255 or more than 64 bits was accepted, after which all six
    drives faulted (SYNC lost) and ``reset`` failed ("axis 1 stuck..."). The drive refuses such a
    map with its abort code; the cabinet stops with 0xFF22 on that axis alone and resets."""
    op.ready("T2")
    node = third_node.add_node(3, str(EDS_PATH))
    node.sdo.RESPONSE_TIMEOUT = 2.0
    driver = LockstepDriver(op, step=0.008, pause=0.0005)
    refused = []
    try:
        for index, sub, value in ((0x1A00, 1, 0xFFFF0020), (0x1A00, 0, 255), (0x1A01, 1, 0x606C0040)):
            try:
                node.sdo[index][sub].raw = value
            except canopen.SdoAbortedError as exc:
                refused.append(exc.code)
    finally:
        driver.close()
    assert len(refused) == 3, [hex(c) for c in refused]
    op.advance(0.2)
    active = codes(op)
    assert ("0xFF22", 3) in active and not any(axis != 3 for _, axis in active), active
    op.release()
    op.ok("reset")
    op.ready("T2")
    op.advance(0.2)
    assert op.state() == State.IDLE and codes(op) == set()
    assert cabinet.kernel.feedback.fresh.all()


def test_a_silenced_axis_whose_heartbeat_a_third_node_spoofs_is_stopped_within_three_cycles(op, cabinet, third_node,
                                                                                            programs):
    """Drive 4 stops sending (its transmitter silenced) while a third node keeps sending its
    heartbeat: the cabinet ran it unsupervised for 1.14 s and then showed J4 65° off. The master
    watches each axis's answer to SYNC, whatever its heartbeat says."""
    spin_j4(op, cabinet, programs)
    op.ok("inject_fault", axis=4, kind="silence")
    for cycles in range(1, 100):
        third_node.send_message(0x704, bytes([0x05]))      # "node 4 is OPERATIONAL"
        op.advance(cabinet.period)
        if ("0xFF25", 4) in codes(op):
            break
    assert cycles <= FEEDBACK_LOST_CYCLES, f"the alarm came after {cycles} cycles"
    assert op.state() == State.FAULT
    shown = cabinet.kernel.feedback.position[3]
    for _ in range(100):                                   # 0.4 s more of spoofed heartbeats
        third_node.send_message(0x704, bytes([0x05]))
        op.advance(cabinet.period)
    op.ok("reset")                                         # its transmitter back: what it really did
    op.advance(0.1)
    q = cabinet.kernel.feedback
    assert q.fresh.all() and np.abs(q.velocity).max() < 1e-3
    assert np.degrees(abs(q.position[3] - shown)) < 20, "J4 moved unseen by " \
        f"{np.degrees(q.position[3] - shown):.1f} deg"


def test_the_cabinet_names_a_stored_file_that_held_something_wrong_and_what_it_did(programs, tmp_path):
    """Stored parameters of the cabinet's drives go at every boot (their factory values are
    restored), silently: a saved 0x6091:1 = 0 or 0x2011 = 1 left no trace, and a stored file of
    nested brackets was a RecursionError in the drive's power-up (the cabinet did not start)."""
    folder = tmp_path / "cabinet-drives"
    folder.mkdir()
    entries = {"6091:01": "00000000", "2011:00": "01", "9999:00": "00", "6085:00": "01", "607D:01": "00000000"}
    (folder / "node-1.json").write_text(json.dumps({"format": 1, "objects": entries}))
    (folder / "node-2.json").write_text("[" * 100_000 + "]" * 100_000)
    (folder / "node-3.json").write_text(" " * (2 << 20))
    (folder / "node-4.json").write_text(json.dumps({"format": 1, "objects": {"2011:00": "00"}}))   # the factory value
    cabinet = VirtualController(clock="lockstep", programs_dir=programs, drive_options={"parameter_dir": folder},
                                alarm_log=tmp_path / "alarms.log", channel=f"rt-stored-{os.getpid()}")
    try:
        op = Operator(cabinet)
        warnings = {a["axis"]: a["text"] for a in op.ok("get_state")["alarms"]
                    if a["code"] == "0xFF0C" and a["severity"] == "warning"}
        assert set(warnings) == {1, 2, 3}, warnings
        one = warnings[1]
        assert str(folder / "node-1.json") in one and "restored the factory values of axis 1" in one
        assert "0x6091:1 Motor revolutions = 0 (factory" in one and "0x2011:0" in one and "= 1 (factory 0)" in one
        assert "0x9999:0 (no such object: invalid)" in one and "0x6085:0" in one and "invalid" in one
        assert "0x607D:1" in one
        assert str(folder / "node-2.json") in warnings[2] and "nested too deeply" in warnings[2]
        assert str(folder / "node-3.json") in warnings[3] and "larger than" in warnings[3]
        assert str(folder / "node-1.json") in (tmp_path / "alarms.log").read_text()
        op.ready("T2")                                  # warnings only: it runs, on factory values
        op.ok("jog", frame="joint", axis=1, direction=1, mode="incremental", step=2.0)
        op.advance(1.0)
        assert op.state() == State.IDLE
        assert np.degrees(cabinet.kernel.feedback.position[0]) == pytest.approx(2.0, abs=0.05)
    finally:
        cabinet.shutdown()
