"""CiA 301 PDOs: transmission types, inhibit time, NMT states, and mapping only by the standard
sequence, each wrong step refused with its abort code while the drive keeps running.

A foreign master (canopen's public API and raw frames, :mod:`tests.drives.conformance`) against
node 1 of the emulated drives.
"""

from __future__ import annotations

import math
import struct
import time

import pytest
from canopen.sdo import SdoCommunicationError

from controller.drives import emulate_drives
from controller.fieldbus import EDS_PATH
from tests.drives.conformance import SYNC_MODES, SYNC_PERIODS, FrameCounter, abort_code, enable, foreign_master, increments_per_rad, wait_for

NOT_VALID = 0x80000000


@pytest.fixture
def drives(robot, channel):
    with emulate_drives(robot, channel=channel) as drives:
        yield drives


def _map_tpdo1(node, objects, trans_type, **timing):
    node.tpdo.read()
    pdo = node.tpdo[1]
    pdo.clear()
    for obj in objects:
        pdo.add_variable(obj)
    pdo.trans_type = trans_type
    for name, value in timing.items():
        setattr(pdo, name, value)
    pdo.enabled = True
    pdo.save()


def _syncs(network, frames, count):
    """``count`` SYNC frames, each after the drive answered the one before (or 20 ms)."""
    for _ in range(count):
        network.sync.transmit()
        time.sleep(0.01)


def test_a_tpdo_of_type_3_goes_out_every_third_sync(drives, channel):
    with foreign_master(channel, str(EDS_PATH), "stopped", operational=False) as (network, node):
        _map_tpdo1(node, (0x6041, 0x6064), 3)
        frames = FrameCounter(network, 0x181)
        node.nmt.state = "OPERATIONAL"
        _syncs(network, frames, 30)
        assert frames.count() == 10


def test_an_acyclic_synchronous_tpdo_goes_out_at_a_sync_after_its_data_changed(drives, channel):
    with foreign_master(channel, str(EDS_PATH), "stopped", operational=False) as (network, node):
        _map_tpdo1(node, (0x6041,), 0)
        frames = FrameCounter(network, 0x181)
        node.nmt.state = "OPERATIONAL"
        _syncs(network, frames, 10)
        assert frames.count() == 1                   # the first one; the statusword stands still
        node.sdo[0x6040].raw = 0x06                  # READY TO SWITCH ON: the statusword changes
        assert frames.count() == 1                   # ... but only the next SYNC sends it
        _syncs(network, frames, 5)
        assert frames.count() == 2


@pytest.mark.parametrize("sync", SYNC_MODES)
def test_the_inhibit_time_spaces_event_driven_tpdos(robot, channel, stepped, sync):
    """Position actual in a type-254 TPDO while the axis moves: a frame on every change, but
    never two within the inhibit time 0x1800:3 (50 ms), whatever SYNC does. On simulated bus
    time (the drives in lockstep, the ``stepped`` fixture's ticks and SYNCs; the frames'
    stamps), so that a busy host cannot space the frames."""
    with emulate_drives(robot, channel=channel) as drives:
        drives.simulation.lockstep = True          # the drives' time: the frames' stamps
        with foreign_master(channel, str(EDS_PATH), "stopped", operational=False) as (network, node):
            _map_tpdo1(node, (0x6064,), 254, inhibit_time=500)     # 100 us units
            node.nmt.state = "OPERATIONAL"
            period = SYNC_PERIODS[sync]
            ipr = increments_per_rad(node)
            step = node.sdo[0x60C2][1].raw * 10.0 ** node.sdo[0x60C2][2].raw    # the axis step [s]
            enable(node, 3)
            node.sdo[0x60FF].raw = round(math.radians(10.0) * ipr)
            stepped.run(0.1, period)                               # (moving: a change every step)
            node.sdo[0x6041].raw            # answered after the ticks: their frames are all out
            stepped.drain().clear()
            stepped.run(0.6, period)
            node.sdo[0x6041].raw
            times = [msg.timestamp for msg in stepped.drain() if msg.arbitration_id == 0x181]
        gaps = [round(b - a, 4) for a, b in zip(times, times[1:])]
        assert len(times) >= 10, gaps
        assert all(0.050 - 1e-6 <= gap <= 0.050 + step + 0.001 for gap in gaps), gaps


def test_pdos_live_only_in_operational_and_sdo_is_silent_in_stopped(drives, channel):
    with foreign_master(channel, str(EDS_PATH), "stopped", operational=False) as (network, node):
        _map_tpdo1(node, (0x6041,), 1)
        node.rpdo.read()
        rpdo = node.rpdo[1]
        rpdo.clear()
        rpdo.add_variable(0x6040)
        rpdo.trans_type = 1
        rpdo.enabled = True
        rpdo.save()
        frames = FrameCounter(network, 0x181)
        network.send_message(0x201, struct.pack("<H", 0x06))       # in PRE-OPERATIONAL: dropped
        network.sync.transmit()
        node.nmt.state = "OPERATIONAL"
        network.sync.transmit()
        assert wait_for(lambda: frames.count() >= 1, timeout=1.0)
        assert node.sdo[0x6041].raw & 0x6F == 0x40                # still SWITCH ON DISABLED
        assert frames.count() == 1                                  # none before OPERATIONAL
        node.nmt.state = "STOPPED"
        node.sdo.RESPONSE_TIMEOUT = 0.3
        with pytest.raises(SdoCommunicationError):
            node.sdo[0x1000].raw
        network.sync.transmit()
        time.sleep(0.05)
        assert frames.count() == 1
        node.nmt.state = "PRE-OPERATIONAL"
        assert node.sdo[0x1000].raw == 0x00020192


def test_every_wrong_mapping_step_is_refused_with_its_abort_code_and_the_drive_runs_on(drives, channel):
    with foreign_master(channel, str(EDS_PATH), "running") as (network, node):
        frames = FrameCounter(network, 0x181, 0x281, 0x381, 0x481)
        comm, mapping = node.sdo[0x1A00 - 0x200], node.sdo[0x1A00]
        cob = comm[1].raw
        assert not cob & NOT_VALID                                  # TPDO 1 is valid
        assert abort_code(lambda: mapping[1].__setattr__("raw", 0x60410010)) == 0x08000022
        assert abort_code(lambda: mapping[0].__setattr__("raw", 0)) == 0x08000022
        comm[1].raw = cob | NOT_VALID
        assert abort_code(lambda: mapping[1].__setattr__("raw", 0x60410010)) == 0x08000022   # sub 0 is not 0
        mapping[0].raw = 0
        entries = {0x10000020: 0x06040041,     # device type: not mappable
                   0x5FFF0010: 0x06020000,     # no such object
                   0x60410510: 0x06090011,     # no such sub-index
                   0x60410020: 0x06040043}     # the statusword is 16 bits, not 32
        for entry, code in entries.items():
            assert abort_code(lambda: mapping[1].__setattr__("raw", entry)) == code, hex(entry)
        for sub, entry in ((1, 0x60640020), (2, 0x606C0020), (3, 0x60F40020)):
            mapping[sub].raw = entry
        assert abort_code(lambda: mapping[0].__setattr__("raw", 3)) == 0x06040042       # 12 bytes
        assert abort_code(lambda: mapping[0].__setattr__("raw", 9)) == 0x06040042
        assert abort_code(lambda: comm[0].__setattr__("raw", 3)) == 0x06010002         # read-only
        mapping[0].raw = 2                                          # position + velocity: 8 bytes
        comm[1].raw = cob
        assert abort_code(lambda: comm[1].__setattr__("raw", 0x1F1)) == 0x06090030     # COB-ID while valid
        assert abort_code(lambda: comm[3].__setattr__("raw", 10)) == 0x08000022        # inhibit while valid
        assert abort_code(lambda: comm[2].__setattr__("raw", 250)) == 0x06090030       # reserved type
        rcomm, rmapping = node.sdo[0x1400], node.sdo[0x1600]
        rcomm[1].raw = rcomm[1].raw | NOT_VALID
        rmapping[0].raw = 0
        assert abort_code(lambda: rmapping[1].__setattr__("raw", 0x60410010)) == 0x06040041  # read-only: no RPDO
        frames.clear()
        time.sleep(0.1)
        assert frames.count(0x181) > 10
        assert all(length <= 8 for _, _, length in frames.frames)
        assert node.sdo[0x1000].raw == 0x00020192
