"""The drives over a serial line: python-can's ``serial`` interface at both ends of a real pty pair.

Its frames carry 32-bit milliseconds: the drives' frames must carry stamps it can represent
(counted from the bus's start, wrapped), and the frames they receive carry the master's count,
which must not become the drives' time (their SYNC intervals and watchdogs). The pty test
is skipped where pyserial is not installed.
"""

from __future__ import annotations

import contextlib
import math
import os
import select
import struct
import threading
import time

import canopen
import pytest

from controller.drives import emulate_drives
from controller.fieldbus import EDS_PATH
from controller.fieldbus.stamps import TransportClock
from tests.drives.conformance import enable, increments_per_rad, wait_for

TARGET_REACHED = 1 << 10


@contextlib.contextmanager
def null_modem():
    """Two pty pairs whose master sides a thread joins, as a null-modem cable joins two serial
    ports: (device of one end, device of the other)."""
    ends = [os.openpty(), os.openpty()]          # (master fd, slave fd) each
    masters = [ends[0][0], ends[1][0]]
    stop = threading.Event()

    def relay():
        while not stop.is_set():
            ready, _, _ = select.select(masters, [], [], 0.05)
            for fd in ready:
                try:
                    data = os.read(fd, 4096)
                    os.write(masters[1] if fd == masters[0] else masters[0], data)
                except OSError:                  # an end closed
                    return

    thread = threading.Thread(target=relay, name="null modem", daemon=True)
    thread.start()
    try:
        yield os.ttyname(ends[0][1]), os.ttyname(ends[1][1])
    finally:
        stop.set()
        thread.join(timeout=1.0)
        for fd in (fd for pair in ends for fd in pair):
            os.close(fd)


def test_the_drives_over_a_serial_line_boot_answer_and_move(robot):
    """Boot-ups stamped from the bus's start (not epoch time, which the interface refuses),
    SDO, and a profile move with the master's SYNC every 4 ms, which (stamped with the master's
    count) would otherwise trip the drives' SYNC-loss watchdog 0x2010 at once."""
    pytest.importorskip("serial")                 # python-can's serial interface needs pyserial
    with null_modem() as (drives_end, master_end):
        network = canopen.Network()
        network.connect(interface="serial", channel=master_end)
        boot_ups: list[float] = []
        network.subscribe(0x701, lambda can_id, data, stamp: boot_ups.append(stamp))
        try:
            with emulate_drives(robot, interface="serial", channel=drives_end):
                assert wait_for(lambda: boot_ups, timeout=2.0), "no boot-up over the serial line"
                assert 0.0 <= boot_ups[0] < 60.0      # counted from the bus's start [s]
                node = canopen.BaseNode402(1, str(EDS_PATH))
                node.sdo.RESPONSE_TIMEOUT = 2.0
                network.add_node(node)
                assert node.sdo[0x1000].raw == 0x00020192          # CiA 402 servo drive
                node.nmt.state = "OPERATIONAL"
                network.sync.start(0.004)
                ipr = increments_per_rad(node)
                enable(node, 1)
                target = node.sdo[0x6064].raw + round(math.radians(2.0) * ipr)
                node.sdo[0x607A].raw = target
                node.sdo[0x6040].raw = 0x1F
                node.sdo[0x6040].raw = 0x0F
                assert wait_for(lambda: node.sdo[0x6041].raw & TARGET_REACHED, timeout=2.0)
                assert node.sdo[0x6041].raw & 0x6F == 0x27                  # still enabled
                assert abs(node.sdo[0x6064].raw - target) <= node.sdo[0x6067].raw
        finally:
            network.sync.stop()
            network.disconnect()


def test_stamps_on_a_narrow_transport_wrap_within_its_field():
    """Past 2**32 ms (49.7 days) the count starts again; a stamp always packs as the serial
    interface packs it."""
    start = 1.7e9
    clock = TransportClock(0.001, 2 ** 32, start=start)
    assert clock.wire(start + 1.5) == pytest.approx(1.5)
    for t in (start, start + 2 ** 32 * 0.001 - 1e-4, start + 2 ** 32 * 0.001 + 2.0, start + 1e9):
        stamp = clock.wire(t)
        struct.pack("<I", int(stamp * 1000))                      # what python-can's serial does
        assert 0.0 <= stamp < 2 ** 32 * 0.001
    assert clock.wire(start + 2 ** 32 * 0.001 + 2.0) == pytest.approx(2.0)
