"""How the drive stops (CiA 402 option codes), driven through canopen's BaseNode402.

Each test runs J1 at 90 deg/s in profile velocity, then stops it; the distance it travels
after the command is ``v**2 / (2 d)`` of the option's deceleration ``d`` (plus at most one SYNC
period of travel: the command arrives between two SYNCs, and the travel at speed between the
start position's reading and the command's sending, which a busy host stretches). ``d`` is the slow-down ramp 0x6084,
the quick-stop ramp 0x6085, or, for "current limit" and "voltage limit", the peak torque's
deceleration (the axis model has no voltage limit); "disable drive function" (0) brakes at once.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import pytest

from controller.drives import emulate_drives
from controller.fieldbus import EDS_PATH
from controller.robot import load_robot
from tests.drives.canopen_user import SYNC_PERIOD, user_network, value, wait_until

J1 = load_robot("sr4c").joints[0]
IPR = J1.encoder_increments * J1.gear_ratio / (2 * math.pi)
V = math.radians(90.0)
SLOW_DOWN = math.radians(800.0)          # 0x6084 profile deceleration [rad/s^2]
QUICK = math.radians(1600.0)             # 0x6085 quick stop deceleration
LAG = math.radians(0.3)                  # the position loop's lag, caught up while stopping


@pytest.fixture
def running(robot, channel):
    """J1 enabled in profile velocity at 90 deg/s: (node, drives)."""
    with emulate_drives(robot, channel=channel) as drives:
        with user_network(channel, str(EDS_PATH)) as (network, nodes):
            node = nodes[1]
            node.sdo[0x6084].raw = round(SLOW_DOWN * IPR)
            node.sdo[0x6085].raw = round(QUICK * IPR)
            yield node, drives


@dataclass
class Start:
    """Where J1 was when it ran at speed, when that was read, and how long after it the stop
    command went out [s]."""

    position: float
    read_at: float
    late: float = 0.0


def command(node, word: int, start: Start) -> None:
    """Send controlword ``word``, noting how long after ``start`` was read it went out."""
    node.controlword = word
    start.late = time.monotonic() - start.read_at


def run(node) -> Start:
    node.op_mode = "PROFILED VELOCITY"
    node.state = "OPERATION ENABLED"
    node.sdo[0x60FF].raw = round(V * IPR)
    assert wait_until(node, lambda: node.statusword & (1 << 10) and value(node, 0x606C) > 0)
    return Start(value(node, 0x6064), time.monotonic())


def travelled(node, start: Start) -> tuple[float, float]:
    """(distance from the start position [rad], the stop command's lateness [s])."""
    assert wait_until(node, lambda: abs(value(node, 0x606C)) < math.radians(0.05) * IPR)
    assert wait_until(node, lambda: True)
    return (value(node, 0x6064) - start.position) / IPR, start.late


def assert_ramp(travel: tuple[float, float], deceleration):
    distance, late = travel
    expected = V * V / (2 * deceleration) if deceleration else 0.0
    assert expected - LAG <= distance <= expected + V * (SYNC_PERIOD + late) + LAG, (distance, expected, late)


def current_limit_deceleration(robot):
    joint = robot.joints[0]
    d = joint.drive
    inertia = d.rotor_inertia * joint.gear_ratio ** 2 + d.load_inertia
    return d.peak_torque * joint.gear_ratio / inertia


@pytest.mark.parametrize("option, deceleration, final", [
    (0, None, "SWITCH ON DISABLED"), (1, SLOW_DOWN, "SWITCH ON DISABLED"),
    (2, QUICK, "SWITCH ON DISABLED"), (3, "torque", "SWITCH ON DISABLED"),
    (4, "torque", "SWITCH ON DISABLED"), (5, SLOW_DOWN, "QUICK STOP ACTIVE"),
    (6, QUICK, "QUICK STOP ACTIVE"), (7, "torque", "QUICK STOP ACTIVE"),
    (8, "torque", "QUICK STOP ACTIVE"),
])
def test_quick_stop_option_codes(running, robot, option, deceleration, final):
    node, drives = running
    node.sdo[0x605A].raw = option
    start = run(node)
    command(node, 0x02, start)                        # quick stop
    distance = travelled(node, start)
    if deceleration == "torque":
        deceleration = current_limit_deceleration(robot)
    assert_ramp(distance, deceleration if deceleration else 1e9)
    assert wait_until(node, lambda: node.state == final)
    if final == "QUICK STOP ACTIVE":
        node.state = "OPERATION ENABLED"                      # transition 16 back
        assert node.state == "OPERATION ENABLED"


@pytest.mark.parametrize("option", [0, 1])
def test_shutdown_option_code(running, option):
    node, drives = running
    node.sdo[0x605B].raw = option
    start = run(node)
    command(node, 0x06, start)                        # shutdown
    if option == 1:                                           # still enabled while it ramps down
        assert wait_until(node, lambda: True) and node.state == "OPERATION ENABLED"
    distance = travelled(node, start)
    assert_ramp(distance, SLOW_DOWN if option else 1e9)
    assert wait_until(node, lambda: node.state == "READY TO SWITCH ON")


@pytest.mark.parametrize("option", [0, 1])
def test_disable_operation_option_code(running, option):
    node, drives = running
    node.sdo[0x605C].raw = option
    start = run(node)
    command(node, 0x07, start)                        # disable operation
    distance = travelled(node, start)
    assert_ramp(distance, SLOW_DOWN if option else 1e9)
    assert wait_until(node, lambda: node.state == "SWITCHED ON")


@pytest.mark.parametrize("option, deceleration", [(1, SLOW_DOWN), (2, QUICK), (3, "torque"), (4, "torque")])
def test_halt_option_code_stops_and_resumes(running, robot, option, deceleration):
    node, drives = running
    if deceleration == "torque":
        deceleration = current_limit_deceleration(robot)
    node.sdo[0x605D].raw = option
    start = run(node)
    command(node, 0x10F, start)                       # halt
    distance = travelled(node, start)
    assert_ramp(distance, deceleration)
    assert node.state == "OPERATION ENABLED" and node.statusword & (1 << 10)
    node.controlword = 0x0F                                   # halt released: runs on
    assert wait_until(node, lambda: value(node, 0x606C) > 0.9 * V * IPR)


@pytest.mark.parametrize("option, deceleration", [(0, None), (1, SLOW_DOWN), (2, QUICK), (3, "torque"),
                                                 (4, "torque")])
def test_fault_reaction_option_code_and_error_objects(running, robot, option, deceleration):
    node, drives = running
    if deceleration == "torque":
        deceleration = current_limit_deceleration(robot)
    node.sdo[0x605E].raw = option
    node.sdo[0x1003][0].raw = 0                               # clear the error history
    start = run(node)
    drives.faults.drive_fault(1, "overcurrent")
    distance = travelled(node, start)
    assert_ramp(distance, deceleration or 1e9)
    assert wait_until(node, lambda: node.state == "FAULT")
    assert node.sdo[0x603F].raw == 0x2310
    assert node.sdo[0x1001].raw & 0x03 == 0x03                # generic + current
    assert node.sdo[0x1003][0].raw == 1 and node.sdo[0x1003][1].raw == 0x2310
    node.reset_from_fault()
    assert node.sdo[0x603F].raw == 0 and node.sdo[0x1001].raw == 0
    assert node.sdo[0x1003][1].raw == 0x2310                   # the history stays


def test_option_codes_out_of_range_are_refused(running):
    node, drives = running
    for index, bad in ((0x605A, 9), (0x605B, 2), (0x605C, -1), (0x605D, 0), (0x605E, 5)):
        with pytest.raises(Exception, match="0x06090030|[Vv]alue range"):
            node.sdo[index].raw = bad
