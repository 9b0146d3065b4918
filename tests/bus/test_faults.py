"""Faults: each brings the master to a fault state naming the axis and the code; reset recovers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from controller.bus import CanopenMaster, FaultInjector
from controller.drives import emulate_drives
from controller.errors import DriveStateError


def ramp(master, v, cycles, q0=None):
    """Cycle with every joint moving at ``v`` (6,) rad/s; returns the list of feedback."""
    q0 = master.feedback.position.copy() if q0 is None else q0
    out = []
    for k in range(1, cycles + 1):
        out.append(master.cycle(q0 + np.asarray(v) * k * master.period))
    return out


def alarms_of(master, code):
    return sorted({a.axis for a in master.active_alarms if a.code == code})


def test_following_error_beyond_the_window_faults_the_axis(robot, channel):
    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel, following_error_window=math.radians(0.05)) as master:
            master.start()
            v = np.zeros(6)
            v[3] = math.radians(90)          # J4: (1 - 0.8) v / Kp = 0.09 deg > 0.05 deg
            fb = ramp(master, v, 60)[-1]
            assert fb.state[3] == "FAULT"
            assert [s for i, s in enumerate(fb.state) if i != 3] == ["OPERATION ENABLED"] * 5
            assert master.fault.axis == 4 and master.fault.code == 0x8611
            assert "axis 4: 0x8611 following error" in str(master.fault)


def test_a_blocked_axis_faults_with_following_error_and_reset_recovers(cell):
    drives, master = cell
    master.faults.inject(3, "following_error")
    fb = ramp(master, np.radians([0, 0, 60, 0, 0, 0]), 80)[-1]
    assert fb.state[2] == "FAULT" and alarms_of(master, 0x8611) == [3]
    fb = master.fault_reset([3])
    assert fb.state[2] == "SWITCH ON DISABLED" and master.fault is None
    fb = master.enable()
    assert fb.enabled
    fb = ramp(master, np.radians([0, 0, 30, 0, 0, 0]), 20)[-1]
    assert fb.enabled and abs(fb.velocity[2] - math.radians(30)) < math.radians(3)


def test_software_position_limit(robot, channel):
    start = np.radians([0, 79, 0, 0, 30, 0])         # J2 one degree below its 80 deg limit
    with emulate_drives(robot, channel=channel, start_position=start) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel) as master:
            master.start()
            out = ramp(master, np.radians([0, 20, 0, 0, 0, 0]), 30)
            states = [fb.state[1] for fb in out]
            assert "FAULT" in states
            assert alarms_of(master, 0x8612) == [2]
            assert max(fb.position[1] for fb in out) <= robot.joints[1].upper + 1e-6


def test_heartbeat_loss_is_an_alarm_of_the_master(cell):
    drives, master = cell
    master.faults.inject(4, "heartbeat")
    ramp(master, np.zeros(6), int(master.heartbeat_timeout / master.period) + 20)
    lost = [a for a in master.active_alarms if a.code == 0x8130]
    assert [a.axis for a in lost] == [4] and lost[0].source == "master"
    assert "heartbeat" in lost[0].meaning


def test_fault_reset_after_heartbeat_loss_stays_clear(cell):
    """Once the node speaks again, a reset clears the loss for good: no alarm on the next cycles."""
    drives, master = cell
    master.faults.inject(4, "heartbeat")
    ramp(master, np.zeros(6), int(master.heartbeat_timeout / master.period) + 20)
    assert alarms_of(master, 0x8130) == [4]
    master.faults.clear()
    master.fault_reset()
    ramp(master, np.zeros(6), 3)
    assert alarms_of(master, 0x8130) == []
    ramp(master, np.zeros(6), int(master.heartbeat_timeout / master.period) + 20)
    assert alarms_of(master, 0x8130) == []


def test_sync_loss_faults_every_drive(cell):
    drives, master = cell
    master.faults.drop(1.0, cob_ids=[0x080])
    out = ramp(master, np.zeros(6), 6)
    assert not out[-1].fresh.any()                    # no SYNC, no TPDO
    assert alarms_of(master, 0x8700) == [1, 2, 3, 4, 5, 6]
    master.faults.clear()
    fb = master.cycle(None)
    assert fb.state == ("FAULT",) * 6
    fb = master.fault_reset()
    assert fb.state == ("SWITCH ON DISABLED",) * 6 and master.fault is None
    assert master.enable().enabled


def test_rpdo_loss_faults_the_axis(cell):
    drives, master = cell
    master.faults.drop(1.0, cob_ids=[0x205])
    fb = ramp(master, np.zeros(6), 8)[-1]
    assert fb.state[4] == "FAULT" and alarms_of(master, 0x8250) == [5]


@pytest.mark.parametrize("kind, code", [("encoder", 0x7305), ("overcurrent", 0x2310)])
def test_injected_drive_fault_sends_emcy(cell, kind, code):
    drives, master = cell
    master.faults.inject(2, kind)
    fb = ramp(master, np.zeros(6), 2)[-1]
    assert fb.state[1] == "FAULT"
    assert master.fault.axis == 2 and master.fault.code == code and master.fault.source == "emcy"
    assert master.alarms.get_nowait().code == code
    with master.sdo(2) as sdo:
        assert sdo[0x603F].raw == code
    with pytest.raises(DriveStateError, match=r"axis 2 .*stuck in FAULT.*fault_reset") as err:
        master.enable(timeout=0.02)
    assert (err.value.axis, err.value.state, err.value.code) == (2, "FAULT", code)
    master.fault_reset([2])
    assert master.enable().enabled


def test_quick_stop_stops_within_the_quick_stop_deceleration(cell, robot):
    drives, master = cell
    v = np.radians([60, 60, 60, 90, 90, 120])
    q0 = master.feedback.position.copy()
    out = ramp(master, v, 150, q0)
    stop_at = out[-1].position.copy()
    master.quick_stop()
    q_end = q0 + v * 150 * master.period
    states, speeds, targets = [], [], [stop_at]
    for k in range(1, 200):
        fb = master.cycle(q_end + v * k * master.period)   # targets keep going: ignored
        states.append(fb.state[0])
        speeds.append(np.abs(fb.velocity))
        if all(st == "OPERATION ENABLED" for st in fb.state):
            targets.append(fb.target)
        if fb.state == ("SWITCH ON DISABLED",) * 6:
            break
    # the master's own ramp (stop_ramp): setpoints slow down every cycle, the drives stay enabled
    # until the axes stand (their own quick-stop ramp, which another node could change, unused)
    assert set(states) == {"OPERATION ENABLED", "SWITCH ON DISABLED"}
    setpoint_speed = np.abs(np.diff(np.array(targets), axis=0))
    assert np.all(np.diff(setpoint_speed, axis=0) <= 1e-5)      # (whole increments)
    assert fb.state == ("SWITCH ON DISABLED",) * 6
    decel = 2.0 * robot.limits.acceleration
    distance = np.abs(fb.position - stop_at)
    allowed = v**2 / (2 * decel) + 3 * v * master.period      # ramp + a few periods of reaction
    assert np.all(distance <= allowed)
    stop_time = len(states) * master.period
    assert stop_time <= np.max(v / decel) + 5 * master.period


def test_silent_node_goes_stale_and_loses_its_heartbeat(cell):
    drives, master = cell
    master.faults.silence(6)
    out = ramp(master, np.zeros(6), int(master.heartbeat_timeout / master.period) + 20)
    assert not out[-1].fresh[5] and out[-1].fresh[:5].all()
    assert master.statistics().missing_tpdos >= len(out)
    assert alarms_of(master, 0x8130) == [6]


def test_a_delayed_rpdo_adds_one_period_of_following_error(cell, robot):
    drives, master = cell
    master.faults.delay(1.0, periods=1, cob_ids=[0x201])
    v = np.radians(30) * np.ones(6)
    fb = ramp(master, v, 150)[-1]
    extra = fb.following_error[0] - fb.following_error[2]   # J1 and J3 share their tuning
    assert extra == pytest.approx(v[0] * master.period, rel=0.05)


def test_dropped_share_of_tpdos_is_deterministic_per_seed(robot, channel):
    def run(name):
        with emulate_drives(robot, channel=name) as drives:
            with CanopenMaster(robot, simulation=drives.simulation, channel=name, faults=FaultInjector(seed=7)) as master:
                master.start()
                master.faults.drop(0.2, cob_ids=[0x181, 0x182, 0x183])
                out = ramp(master, np.zeros(6), 50)
                return [tuple(fb.fresh) for fb in out]
    first, second = run(channel + "a"), run(channel + "b")
    assert first == second
    stale = sum(not f[0] for f in first)
    assert 3 <= stale <= 20
