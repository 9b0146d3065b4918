"""Realtime clock (short runs, no timing asserted), frame monitors, and other interfaces."""

from __future__ import annotations

import os
import queue
import time

import can
import numpy as np
import pytest

from controller.bus import CanopenMaster
from controller.drives import emulate_drives
from controller.errors import BusConfigError


def wait_for(condition, timeout=2.0):
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            return False
        time.sleep(0.005)
    return True


# Under a loaded machine a realtime master may stall for a few periods; a real drive would then
# fault with SYNC lost, which is right but not what these tests are about: generous time-outs.
PATIENT = dict(clock="realtime", sync_timeout_periods=100, heartbeat_timeout=2.0)


def test_realtime_cycles_report_jitter_and_late_cycles(robot, channel):
    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel, **PATIENT) as master:
            fb = master.start()
            assert fb.enabled
            for _ in range(40):
                fb = master.cycle(None)
            stats = master.statistics()
            assert stats.cycles >= 40
            assert 0.0 <= stats.jitter_p50 <= stats.jitter_p99 <= stats.jitter_max
            assert stats.late_cycles <= stats.cycles
            assert 0.0 < stats.load < 1.0
            assert master.disable().state == ("SWITCH ON DISABLED",) * 6


def test_realtime_drives_send_heartbeats_between_cycles(robot, channel):
    seen = set()
    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel, **PATIENT) as master:
            master.add_listener(lambda msg: seen.add(msg.arbitration_id))
            master.boot()
            master.configure()
            assert wait_for(lambda: {0x701, 0x702, 0x703, 0x704, 0x705, 0x706} <= seen)


def test_a_listener_sees_sent_and_received_frames_in_lockstep(cell):
    drives, master = cell
    frames: queue.Queue = queue.Queue()

    class Monitor(can.Listener):
        def on_message_received(self, msg):
            frames.put(msg)

    monitor = Monitor()
    master.add_listener(monitor)
    master.cycle(None)
    master.remove_listener(monitor)
    master.cycle(None)
    got = [frames.get_nowait() for _ in range(frames.qsize())]
    tx = [m.arbitration_id for m in got if not m.is_rx]
    rx = [m.arbitration_id for m in got if m.is_rx]
    assert tx == [0x201, 0x202, 0x203, 0x204, 0x205, 0x206, 0x080]
    assert {0x181, 0x281, 0x186, 0x286} <= set(rx) and len(rx) >= 12


def test_a_plain_python_can_bus_can_watch_the_channel(cell):
    drives, master = cell
    with can.Bus(interface="virtual", channel=master.channel) as watcher:
        master.cycle(None)
        ids = []
        while (msg := watcher.recv(0.0)) is not None:
            ids.append(msg.arbitration_id)
    assert 0x080 in ids and 0x181 in ids


def test_a_watcher_gets_the_cyclic_frames_as_complete_python_can_messages(cell):
    """The cyclic frames are built the quick way; a third-party tool on the channel still gets
    messages with every field python-can's own constructor would give them."""
    import copy
    import pickle

    drives, master = cell
    with can.Bus(interface="virtual", channel=master.channel) as watcher:
        master.cycle(None)
        got = []
        while (msg := watcher.recv(0.0)) is not None:
            got.append(msg)
    assert len(got) >= 19
    for msg in got:
        assert isinstance(msg, can.Message)
        plain = can.Message(timestamp=msg.timestamp, arbitration_id=msg.arbitration_id, is_extended_id=False,
                            channel=msg.channel, dlc=len(msg.data), data=bytes(msg.data), is_rx=msg.is_rx)
        assert msg.equals(plain, timestamp_delta=0.0, check_channel=True, check_direction=True)
        assert (msg.is_fd, msg.bitrate_switch, msg.error_state_indicator, msg.is_remote_frame,
                msg.is_error_frame) == (False,) * 5
        assert isinstance(msg.data, bytearray) and msg.dlc == len(msg.data) and str(msg)
        assert copy.copy(msg).equals(msg) and pickle.loads(pickle.dumps(msg)).equals(msg)


def test_cell_buses_pass_frames_raw_and_every_reader_gets_them_all_in_order(channel):
    """Between two cell buses the frames of a send travel as one list of raw frames; the
    receiving owner takes them as they are, python-can's recv() gives Messages, and a plain
    python-can bus on the channel gets every frame as a Message, all in the order sent."""
    from controller.fieldbus.virtual_bus import CellVirtualBus

    frames = [(0x181, b"\x27\x06\x01\x00\x00\x00"), (0x281, bytes(range(8))), (0x080, b"")]
    with CellVirtualBus(channel=channel, preserve_timestamps=True) as sender, \
            CellVirtualBus(channel=channel, preserve_timestamps=True) as owner, \
            CellVirtualBus(channel=channel, preserve_timestamps=True) as tool, \
            can.Bus(interface="virtual", channel=channel) as plain:
        sender.tag = "drives"
        sender.send_frames(frames, [1.0, 2.0, 3.0])
        sender.send_frames(frames[:1], [4.0])
        raw = owner.take_frames()
        assert [(t, i, bytes(d), c) for t, i, d, c in raw] == [
            (1.0, 0x181, frames[0][1], "drives"), (2.0, 0x281, frames[1][1], "drives"),
            (3.0, 0x080, b"", "drives"), (4.0, 0x181, frames[0][1], "drives")]
        assert owner.take_frames() == []
        for got in (tool, plain):
            messages = [got.recv(0.0) for _ in range(4)]
            assert got.recv(0.0) is None
            assert [(m.timestamp, m.arbitration_id, bytes(m.data), m.dlc, m.is_rx) for m in messages] == [
                (1.0, 0x181, frames[0][1], 6, True), (2.0, 0x281, frames[1][1], 8, True),
                (3.0, 0x080, b"", 0, True), (4.0, 0x181, frames[0][1], 6, True)]
            assert all(isinstance(m, can.Message) and isinstance(m.data, bytearray) for m in messages)


def test_unknown_interface_is_a_clear_error(robot):
    with pytest.raises(BusConfigError, match="cannot open CAN interface 'nonexistent'"):
        CanopenMaster(robot, interface="nonexistent", channel="x")


@pytest.mark.socketcan
@pytest.mark.skipif(not os.path.exists("/sys/class/net/vcan0"), reason="no vcan0 SocketCAN interface")
def test_socketcan_vcan0_lockstep_cell(robot):
    with emulate_drives(robot, interface="socketcan", channel="vcan0") as drives:
        with CanopenMaster(robot, interface="socketcan", channel="vcan0", simulation=drives.simulation) as master:
            assert master.start().enabled
            q0 = master.feedback.position.copy()
            for k in range(1, 50):
                fb = master.cycle(q0 + np.radians(10) * k / 50)
            assert fb.enabled and fb.fresh.all()


@pytest.mark.skipif(not hasattr(os, "sched_setscheduler"), reason="no POSIX scheduling on this OS")
def test_realtime_priority_holds_for_the_block_and_is_restored():
    from controller.bus.clock import realtime_priority

    before = os.sched_getscheduler(0)
    with realtime_priority() as granted:
        inside = os.sched_getscheduler(0)
    assert inside == (os.SCHED_FIFO if granted else before)
    assert os.sched_getscheduler(0) == before
    with realtime_priority(enabled=False) as granted:
        assert not granted and os.sched_getscheduler(0) == before
