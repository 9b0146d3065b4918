"""SDO by the book, the objects a CiA 301 / CiA 402 drive owes its master, and its error register.

A foreign master (canopen's public API, :mod:`tests.drives.conformance`) against node 1 of the
emulated drives.
"""

from __future__ import annotations

import math
import time

import canopen
import pytest

from controller.drives import emulate_drives
from controller.fieldbus import EDS_PATH
from tests.drives.conformance import abort_code, enable, foreign_master, increments_per_rad, wait_for

NO_SUB, READ_ONLY, TOO_HIGH = 0x06090011, 0x06010002, 0x06090031


@pytest.fixture
def drives(robot, channel):
    with emulate_drives(robot, channel=channel) as drives:
        yield drives


def test_sdo_answers_only_the_sub_indices_an_object_has(drives, channel):
    with foreign_master(channel, str(EDS_PATH), "stopped") as (network, node):
        sdo = node.sdo
        for index in (0x1000, 0x6041, 0x6064, 0x6060):                # VARs: sub-index 0 only
            assert abort_code(lambda: sdo.upload(index, 1)) == NO_SUB, hex(index)
        beyond = {0x1003: 9, 0x1010: 5, 0x1011: 5, 0x607D: 3, 0x608F: 3, 0x6091: 3, 0x6099: 3, 0x60E3: 15}
        for index, sub in beyond.items():
            assert abort_code(lambda: sdo.upload(index, sub)) == NO_SUB, hex(index)
            assert abort_code(lambda: sdo.upload(index, 0x30)) == NO_SUB, hex(index)
        assert abort_code(lambda: sdo.download(0x607D, 3, b"\x00\x00\x00\x80")) == NO_SUB
        assert abort_code(lambda: sdo.download(0x6041, 0, b"\x00\x00")) == READ_ONLY
        assert abort_code(lambda: sdo.download(0x60E3, 1, b"\x01")) == READ_ONLY
        assert sdo[0x607D][2].raw > sdo[0x607D][1].raw                   # what exists still answers


def test_the_objects_a_master_expects_are_there_and_say_what_the_drive_does(drives, channel):
    od = canopen.import_od(str(EDS_PATH), 1)
    with foreign_master(channel, str(EDS_PATH), "running") as (network, node):
        sdo = node.sdo
        assert sdo[0x1014].raw == 0x80 + 1                             # EMCY COB-ID
        assert sdo[0x1015].raw == 0
        assert sdo[0x1016][0].raw >= 1 and sdo[0x1016][1].raw == 0      # no heartbeat consumed
        assert sdo[0x1029][1].raw in (0, 1, 2)
        assert sdo[0x6007].raw == 1                                     # abort connection: fault
        assert sdo[0x607E].raw == 0
        assert sdo[0x6072].raw > 1000                                   # max torque above rated
        assert 0 < sdo[0x607F].raw < 0x7FFFFFFF
        methods = [sdo[0x60E3][k].raw for k in range(1, sdo[0x60E3][0].raw + 1)]
        assert sorted(methods) == [1, 2, 3, 4, 5, 6, 17, 18, 19, 20, 21, 22, 35, 37]
        for method in methods:
            sdo[0x6098].raw = method                                    # each one accepted
        sdo[0x60FE][2].raw = 0x1
        sdo[0x60FE][1].raw = 0x1
        assert sdo[0x60FE][1].raw == 0x1
        enable(node, 3)
        sdo[0x60FF].raw = round(math.radians(10.0) * increments_per_rad(node))
        assert wait_for(lambda: sdo[0x606B].raw > 0, timeout=1.0)        # velocity demand
        assert abs(sdo[0x6063].raw - sdo[0x6064].raw) < 0.05 * increments_per_rad(node)
        assert sdo[0x6074].raw == pytest.approx(sdo[0x6077].raw, abs=50)
        # limits: in the EDS, and checked when written
        assert (od[0x6007].min, od[0x6007].max) == (0, 3)
        assert od[0x605A].max == 8 and od[0x60C2][1].min == 1
        assert abort_code(lambda: sdo[0x6007].__setattr__("raw", 4)) == TOO_HIGH
        assert abort_code(lambda: sdo[0x607E].__setattr__("raw", 0x80)) == TOO_HIGH
        assert abort_code(lambda: sdo[0x1029][1].__setattr__("raw", 3)) == TOO_HIGH
        assert sdo[0x6007].raw == 1


def test_the_error_register_names_the_errors_class(drives, channel):
    """A following error (0x8611) is a device-profile error, bit 5 of 0x1001, not a
    communication error; an encoder fault (0x7305) the manufacturer's."""
    with foreign_master(channel, str(EDS_PATH), "running") as (network, node):
        ipr = increments_per_rad(node)
        node.sdo[0x6065].raw = round(math.radians(0.5) * ipr)           # window
        node.sdo[0x6066].raw = 10                                        # 10 ms
        enable(node, 3)
        drives.faults.inject(1, "following_error")                      # the axis is held
        node.sdo[0x60FF].raw = round(math.radians(30.0) * ipr)
        emcy = node.emcy.wait(0x8611, timeout=2.0)
        assert emcy is not None and emcy.register == 0x21
        assert node.sdo[0x1001].raw == 0x21
        drives.faults.clear()
        node.sdo[0x6040].raw = 0x80                                      # fault reset
        assert wait_for(lambda: node.sdo[0x1001].raw == 0, timeout=1.0)
        enable(node, 3)
        drives.faults.inject(1, "encoder")
        emcy = node.emcy.wait(0x7305, timeout=2.0)
        assert emcy is not None and node.sdo[0x1001].raw == 0x81


def test_a_consumed_heartbeat_that_stops_is_a_communication_error(drives, channel):
    """0x1016:1 watches node 0x7E's heartbeat (50 ms): when it stops, the enabled drive reacts
    as 0x6007 says (1: fault, EMCY 0x8130 with the communication bit)."""
    with foreign_master(channel, str(EDS_PATH), "stopped") as (network, node):
        node.sdo[0x1016][1].raw = 0x7E << 16 | 50
        enable(node, 3)
        for _ in range(10):
            network.send_message(0x700 + 0x7E, b"\x05")
            time.sleep(0.01)
        assert node.sdo[0x6041].raw & 0x6F == 0x27                     # still enabled
        emcy = node.emcy.wait(0x8130, timeout=1.0)
        assert emcy is not None and emcy.register & 0x10
        assert wait_for(lambda: node.sdo[0x6041].raw & 0x4F == 0x08, timeout=1.0)   # FAULT


@pytest.mark.parametrize("lockstep", [False, True], ids=["free-running", "lockstep"])
def test_the_actual_position_is_right_from_power_up_without_sync(robot, channel, lockstep):
    """An absolute encoder knows where the axis is at boot: 0x6064 reads -30 deg in
    PRE-OPERATIONAL, with no SYNC and before the drive's first step (it read 0, so a master that
    presets its target from the actual position sent the axis to 0)."""
    start = robot.description.home.copy()
    start[0] = math.radians(-30.0)
    with emulate_drives(robot, channel=channel, start_position=start) as drives:
        drives.simulation.lockstep = lockstep
        with foreign_master(channel, str(EDS_PATH), "stopped") as (network, node):
            ipr = increments_per_rad(node)
            assert math.degrees(node.sdo[0x6064].raw / ipr) == pytest.approx(-30.0, abs=1e-3)
            assert node.sdo[0x6062].raw == node.sdo[0x6064].raw      # the demand where it is
