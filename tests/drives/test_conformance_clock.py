"""The drives keep their own time: profile moves, asynchronous PDOs and the statusword do not
wait for SYNC, with SYNC running, stopped, or at a period other than 0x60C2.

A foreign master (canopen's public API and raw frames, :mod:`tests.drives.conformance`) against
node 1 of the emulated drives, on wall-clock time.
"""

from __future__ import annotations

import math
import struct
import time

import pytest

from controller.drives import emulate_drives
from controller.fieldbus import EDS_PATH
from tests.drives.conformance import SYNC_MODES, SYNC_PERIODS, FrameCounter, enable, foreign_master, increments_per_rad, wait_for

ACK, TARGET_REACHED, INTERNAL_LIMIT, HOMING_ERROR = 1 << 12, 1 << 10, 1 << 11, 1 << 13
SYNC_INTERVAL = 0.020   # [s] the CSP test's SYNC period: five times 0x60C2


@pytest.fixture
def drives(robot, channel):
    with emulate_drives(robot, channel=channel) as drives:
        yield drives


@pytest.mark.parametrize("sync", SYNC_MODES)
def test_a_profile_position_move_runs_on_wall_time_and_ends_in_its_window(drives, channel, sync):
    """12 deg at 40 deg/s: acknowledged at once, done in the profile's time of the wall clock
    (not in SYNC periods), and never past the target by more than the position window."""
    with foreign_master(channel, str(EDS_PATH), sync) as (network, node):
        ipr = increments_per_rad(node)
        speed, acceleration = math.radians(40.0), math.radians(800.0)
        node.sdo[0x6081].raw = round(speed * ipr)
        node.sdo[0x6083].raw = node.sdo[0x6084].raw = round(acceleration * ipr)
        enable(node, 1)
        start = node.sdo[0x6064].raw
        target = start + round(math.radians(12.0) * ipr)
        window = node.sdo[0x6067].raw
        node.sdo[0x607A].raw = target
        node.sdo[0x6040].raw = 0x1F
        began = time.monotonic()
        assert node.sdo[0x6041].raw & ACK                  # within the drive cycle, no SYNC needed
        node.sdo[0x6040].raw = 0x0F
        peak = start
        while time.monotonic() - began < 3.0:
            position = node.sdo[0x6064].raw
            peak = max(peak, position)
            if node.sdo[0x6041].raw & TARGET_REACHED:
                break
        took = time.monotonic() - began
        ideal = math.radians(12.0) / speed + speed / acceleration
        assert node.sdo[0x6041].raw & TARGET_REACHED
        assert 0.7 * ideal < took < 0.7 * ideal + 1.0        # wall time, not SYNC count
        assert abs(node.sdo[0x6064].raw - target) <= window
        assert peak - target <= window


@pytest.mark.parametrize("sync", ("stopped", "other"))
def test_position_advances_at_the_velocity_it_reports(drives, channel, sync):
    """Profile velocity at 20 deg/s: 0x6064 moves by 0x606C per second of wall time."""
    with foreign_master(channel, str(EDS_PATH), sync) as (network, node):
        ipr = increments_per_rad(node)
        enable(node, 3)
        node.sdo[0x60FF].raw = round(math.radians(20.0) * ipr)
        assert wait_for(lambda: node.sdo[0x6041].raw & TARGET_REACHED, timeout=2.0)
        p0, t0 = node.sdo[0x6064].raw, time.monotonic()
        time.sleep(0.3)
        p1, t1 = node.sdo[0x6064].raw, time.monotonic()
        reported = node.sdo[0x606C].raw
        assert reported == pytest.approx(math.radians(20.0) * ipr, rel=0.02)
        assert (p1 - p0) / (t1 - t0) == pytest.approx(reported, rel=0.15)


@pytest.mark.parametrize("sync", SYNC_MODES)
def test_an_event_driven_tpdo_follows_its_event_timer(drives, channel, sync):
    """TPDO 1 of type 255 with a 50 ms event timer: about 20 frames a second, whatever SYNC does."""
    with foreign_master(channel, str(EDS_PATH), sync, operational=False) as (network, node):
        node.tpdo.read()
        pdo = node.tpdo[1]
        pdo.clear()
        pdo.add_variable(0x6041)
        pdo.trans_type = 255
        pdo.event_timer = 50
        pdo.enabled = True
        pdo.save()
        frames = FrameCounter(network, 0x181)
        node.nmt.state = "OPERATIONAL"
        time.sleep(0.1)
        frames.clear()
        time.sleep(0.5)
        assert 7 <= frames.count() <= 12


@pytest.mark.parametrize("sync", SYNC_MODES)
def test_an_event_driven_rpdo_takes_effect_on_receipt(robot, channel, stepped, sync):
    """RPDO 1 of type 255 carrying the controlword: the state changes before any SYNC could
    latch it (the SDO read that follows the frame already sees it). On simulated bus time
    (the drives in lockstep, the ``stepped`` fixture's ticks, SYNCs and the RPDO), so that no
    SYNC can come between the frame and the read."""
    with emulate_drives(robot, channel=channel) as drives:
        drives.simulation.lockstep = True          # the drives' time: the frames' stamps
        with foreign_master(channel, str(EDS_PATH), "stopped", operational=False) as (network, node):
            node.rpdo.read()
            pdo = node.rpdo[1]
            pdo.clear()
            pdo.add_variable(0x6040)
            pdo.trans_type = 255
            pdo.enabled = True
            pdo.save()
            node.nmt.state = "OPERATIONAL"
            period = SYNC_PERIODS[sync]
            for controlword, pattern in ((0x06, 0x21), (0x07, 0x23)):
                stepped.run(0.02, period)
                stepped.send(0x201, struct.pack("<H", controlword), 0.0005)   # between two ticks
                assert node.sdo[0x6041].raw & 0x6F == pattern


@pytest.mark.parametrize("sync", SYNC_MODES)
def test_the_statusword_shows_the_new_modes_bits_right_after_a_mode_change(robot, channel, stepped, sync):
    """Homed by method 35 (bit 12 homing attained), then profile position: bit 12 now means
    set-point acknowledge, and no set-point came. On simulated bus time (the drives in
    lockstep, the ``stepped`` fixture's ticks and SYNCs), so that no SYNC can come between the
    mode change and the read that follows it: the drive's own cycle must have set the bits."""
    with emulate_drives(robot, channel=channel) as drives:
        drives.simulation.lockstep = True          # the drives' time: the frames' stamps
        with foreign_master(channel, str(EDS_PATH), "stopped") as (network, node):
            period = SYNC_PERIODS[sync]
            node.sdo[0x6098].raw = 35
            enable(node, 6)
            node.sdo[0x6040].raw = 0x1F
            stepped.run(0.2, period, until=lambda: node.sdo[0x6041].raw & ACK)
            assert node.sdo[0x6041].raw & ACK                                    # attained
            node.sdo[0x6040].raw = 0x0F
            node.sdo[0x6060].raw = 1
            status = node.sdo[0x6041].raw
            assert not status & ACK and status & TARGET_REACHED


@pytest.mark.parametrize("sync", ("stopped", "other"))
def test_homing_runs_at_its_own_speed_and_ends_at_home(robot, channel, stepped, sync):
    """Method 19 (positive home switch, active from 0 deg up) from -30 deg: the axis searches
    for the switch at 90 deg/s of the drive's own time (not at 0x60C2 per SYNC), comes back
    off it at 10 deg/s and ends homed at the home offset. On simulated bus time (lockstep, the ``stepped`` fixture's ticks and SYNCs). With
    SYNC every 0x60C2, tests/drives/test_homing_canopen.py."""
    start = robot.description.home.copy()
    start[0] = math.radians(-30.0)
    with emulate_drives(robot, channel=channel, start_position=start) as drives:
        drives.simulation.lockstep = True          # the drives' time: the frames' stamps
        with foreign_master(channel, str(EDS_PATH), "stopped") as (network, node):
            period = SYNC_PERIODS[sync]
            ipr = increments_per_rad(node)
            speed = math.radians(90.0) * ipr
            node.sdo[0x6098].raw = 19
            node.sdo[0x6099][1].raw = round(speed)
            node.sdo[0x6099][2].raw = round(math.radians(10.0) * ipr)
            node.sdo[0x609A].raw = round(math.radians(2000.0) * ipr)
            node.sdo[0x607C].raw = 12345
            enable(node, 6)
            stepped.run(0.01, period)      # (0x6064 is 0 until the first axis step after enable)
            node.sdo[0x6040].raw = 0x1F
            stepped.run(0.1, period)                          # past the 45 ms ramp
            p0 = node.sdo[0x6064].raw
            stepped.run(0.1, period)
            assert (node.sdo[0x6064].raw - p0) / 0.1 == pytest.approx(speed, rel=0.05)
            stepped.run(3.0, period, until=lambda: node.sdo[0x6041].raw & (ACK | HOMING_ERROR))
            status = node.sdo[0x6041].raw
            assert status & ACK and not status & HOMING_ERROR
            assert abs(node.sdo[0x6064].raw - 12345) <= node.sdo[0x6067].raw


@pytest.mark.parametrize("sync", SYNC_MODES)
def test_a_clipped_profile_target_sets_internal_limit_active(drives, channel, sync):
    """A target beyond the software limit 0x607D:2 is clipped to it; bit 11 says so."""
    with foreign_master(channel, str(EDS_PATH), sync) as (network, node):
        ipr = increments_per_rad(node)
        start = node.sdo[0x6064].raw
        node.sdo[0x607D][2].raw = start + round(math.radians(1.0) * ipr)
        enable(node, 1)
        node.sdo[0x607A].raw = start + round(math.radians(5.0) * ipr)
        node.sdo[0x6040].raw = 0x1F
        status = node.sdo[0x6041].raw
        assert status & ACK and status & INTERNAL_LIMIT
        node.sdo[0x6040].raw = 0x0F
        assert wait_for(lambda: node.sdo[0x6041].raw & TARGET_REACHED, timeout=2.0)
        assert abs(node.sdo[0x6064].raw - node.sdo[0x607D][2].raw) <= node.sdo[0x6067].raw


@pytest.mark.parametrize("jitter, low, high", ((0, 0.9, 1.1), (1, 0.75, 1.35)))
def test_csp_interpolates_over_the_sync_interval_it_observes(robot, channel, stepped, jitter, low, high):
    """Cyclic synchronous position with SYNC every 20 ms while 0x60C2 says 4 ms: a ramp of
    set-points at 20 deg/s, one a SYNC (RPDO 1, synchronous, sent each ms until its SYNC).
    0x6064, sent by TPDO 1 on every change, moves at every drive step between SYNCs, each by
    the same share of the ramp, ``low`` to ``high`` of it (interpolating over 0x60C2 would reach each
    set-point in one step and wait four), and never passes the last set-point; with SYNCs
    ``jitter`` ms early and late by turns too (over the last interval alone the axis would
    lurch by 0.69-1.29 of its share at 1 ms). On simulated bus time (the drives in lockstep,
    raw frames with their stamps), so that no thread here can make a SYNC late."""
    with emulate_drives(robot, channel=channel) as drives:
        drives.simulation.lockstep = True          # the drives' time: the frames' stamps
        with foreign_master(channel, str(EDS_PATH), "stopped", operational=False) as (network, node):
            node.tpdo.read()
            pdo = node.tpdo[1]                               # statusword, position actual value
            pdo.trans_type = 255
            pdo.inhibit_time = pdo.event_timer = 0
            pdo.save()
            node.nmt.state = "OPERATIONAL"
            ipr = increments_per_rad(node)
            step = node.sdo[0x60C2][1].raw * 10.0 ** node.sdo[0x60C2][2].raw    # the drive's step [s]
            window = node.sdo[0x6067].raw
            enable(node, 8)
            start = node.sdo[0x6064].raw
            per_sync = math.radians(20.0) * ipr * SYNC_INTERVAL
            ramp, hold, ticks = 25, 5, round(SYNC_INTERVAL / 0.001)
            for k in range(ramp + hold):
                late = jitter if k % 2 else -jitter           # [ms] the SYNC early or late
                for _ in range(ticks - 1 + late):             # the set-point for SYNC k
                    stepped.set_point(0x0F, start + round(per_sync * min(k, ramp)), 0.001)
                stepped.send(0x080, b"", 0.001)
            sent = stepped.received()
        reports = [(msg.timestamp, struct.unpack_from("<i", msg.data, 2)[0]) for msg in sent]
        moves = [(round((t1 - t0) / step), p1 - p0) for (t0, p0), (t1, p1) in zip(reports, reports[1:]) if p1 != p0]
        nominal, steps_a_sync = per_sync * step / SYNC_INTERVAL, round(SYNC_INTERVAL / step)
        steady = moves[3 * steps_a_sync:(ramp - 2) * steps_a_sync]      # SYNC 3 to SYNC ramp - 2
        assert len(steady) >= 50, f"{len(moves)} moves reported"
        assert all(steps == 1 for steps, _ in steady), [steps for steps, _ in steady]   # no waiting
        shares = [move / nominal for _, move in steady]
        assert all(low < share < high for share in shares), [round(share, 2) for share in shares]
        final = start + round(per_sync * ramp)
        assert abs(reports[-1][1] - final) <= window
        assert max(p for _, p in reports) <= final + window                # no overshoot
