"""Homing (0x6060 = 6) through canopen's BaseNode402.homing(): each method ends at home."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from controller.drives import emulate_drives
from controller.fieldbus import EDS_PATH
from controller.robot import load_robot
from tests.drives.canopen_user import user_network, value, wait_until

J1 = load_robot("sr4c").joints[0]
IPR = J1.encoder_increments * J1.gear_ratio / (2 * math.pi)     # increments per joint rad
INDEX = 2 * math.pi / J1.gear_ratio                              # one index pulse per motor turn [rad]
HOME_OFFSET = 12345


def inc(deg: float) -> int:
    return round(math.radians(deg) * IPR)


def next_index(edge: float, direction: int) -> float:
    k = math.floor(edge / INDEX) + 1 if direction > 0 else math.ceil(edge / INDEX) - 1
    return k * INDEX


# method -> (J1 start [deg], where home is [rad]); J1's switches: home cam active at and above
# 0 deg (a positive home switch), limit switches at -178 / +178 deg (sr4c.yaml)
POSITIVE_SWITCH = {
    1: (-170.0, next_index(math.radians(-178), +1)),
    2: (170.0, next_index(math.radians(178), -1)),
    17: (-170.0, math.radians(-178)),
    18: (170.0, math.radians(178)),
    3: (-6.0, next_index(0.0, -1)),
    4: (6.0, next_index(0.0, +1)),
    19: (-6.0, 0.0),
    20: (6.0, 0.0),
    35: (7.0, math.radians(7.0)),
    37: (-7.0, math.radians(-7.0)),
}
# a negative home switch (active below 0 deg): methods 5, 6, 21, 22
NEGATIVE_SWITCH = {5: (6.0, next_index(0.0, +1)), 6: (-6.0, next_index(0.0, -1)),
                   21: (6.0, 0.0), 22: (-6.0, 0.0)}


def negative_switch_robot(tmp_path: Path):
    source = Path(load_robot("sr4c").description.source).read_text(encoding="utf-8")
    text = source.replace("switches: {home: 0, negative_limit: -178",
                          "switches: {home: 0, home_active: below, negative_limit: -178", 1)
    path = tmp_path / "sr4c_negative_home.yaml"
    path.write_text(text, encoding="utf-8")
    return load_robot(str(path))


def home_node(node, method, speeds=(90.0, 10.0)):
    """Home J1's ``node`` by ``method`` through BaseNode402.homing(): (ok, statusword)."""
    node.sdo[0x6098].raw = method
    node.sdo[0x6099][1].raw = inc(speeds[0])
    node.sdo[0x6099][2].raw = inc(speeds[1])
    node.sdo[0x609A].raw = inc(2000.0)
    node.sdo[0x607C].raw = HOME_OFFSET
    node.op_mode = "HOMING"
    node.state = "OPERATION ENABLED"
    ok = node.homing(timeout=20)
    status = node.statusword
    assert wait_until(node, lambda: True)
    return ok, status


def home_by(robot, channel, method, start_deg, speeds=(90.0, 10.0)):
    start = robot.description.home.copy()
    start[0] = math.radians(start_deg)
    with emulate_drives(robot, channel=channel, start_position=start) as drives:
        with user_network(channel, str(EDS_PATH)) as (network, nodes):
            node = nodes[1]
            ok, status = home_node(node, method, speeds)
            return ok, status, drives.positions[0], value(node, 0x6064), node


@pytest.mark.parametrize("method", sorted(POSITIVE_SWITCH))
def test_homing_method_ends_at_home_with_the_attained_bit(robot, channel, method):
    start, home = POSITIVE_SWITCH[method]
    ok, status, q, position, node = home_by(robot, channel, method, start)
    assert ok and status & (1 << 12) and not status & (1 << 13)     # attained, no error
    window = math.radians(0.01)
    assert abs(q - home) < window                                  # the axis stands at home
    assert abs(position - HOME_OFFSET) < window * IPR              # where 0x6064 = 0x607C


@pytest.mark.parametrize("method", sorted(NEGATIVE_SWITCH))
def test_homing_on_a_negative_home_switch(tmp_path, channel, method):
    robot = negative_switch_robot(tmp_path)
    start, home = NEGATIVE_SWITCH[method]
    ok, status, q, position, node = home_by(robot, channel, method, start)
    assert ok and status & (1 << 12)
    assert abs(q - home) < math.radians(0.01)
    assert abs(position - HOME_OFFSET) < math.radians(0.01) * IPR


def test_a_home_switch_of_the_wrong_kind_ends_in_homing_error(robot, channel):
    """Method 21 wants a negative home switch; J1's is positive: the search runs to the end
    of the travel and the drive reports a homing error."""
    ok, status, q, position, node = home_by(robot, channel, 21, 6.0, speeds=(200.0, 200.0))
    assert not ok
    assert status & (1 << 13) and not status & (1 << 12)
    assert q > math.radians(179.0)


def test_limit_switches_show_on_digital_inputs(robot, channel):
    start = robot.description.home.copy()
    start[0] = math.radians(179.0)
    with emulate_drives(robot, channel=channel, start_position=start):
        with user_network(channel, str(EDS_PATH)) as (network, nodes):
            assert wait_until(nodes[1], lambda: True)
            assert value(nodes[1], 0x60FD) == 0b110            # positive limit and home switch


def test_an_incremental_drive_has_no_position_until_homed(robot, channel):
    start = robot.description.home.copy()
    start[0] = math.radians(40.0)
    with emulate_drives(robot, channel=channel, start_position=start) as drives:
        with user_network(channel, str(EDS_PATH)) as (network, nodes):
            node = nodes[1]
            node.sdo[0x2011].raw = 1                          # incremental encoder: homing required
            assert abs(node.sdo[0x6064].raw) < 100            # counts from where it powered up
            node.op_mode = "PROFILED POSITION"
            node.state = "OPERATION ENABLED"
            node.sdo[0x607A].raw = inc(10.0)
            node.controlword = 0x1F
            assert not wait_until(node, lambda: node.statusword & (1 << 12), timeout=0.3)
            node.controlword = 0x0F
            assert abs(drives.positions[0] - math.radians(40.0)) < 1e-4   # nothing moved
            assert not node.is_homed()
            node.sdo[0x6098].raw = 19
            node.sdo[0x6099][1].raw = inc(90.0)
            node.sdo[0x6099][2].raw = inc(20.0)
            assert node.homing(timeout=20)
            assert abs(drives.positions[0]) < math.radians(0.01)
            node.op_mode = "PROFILED POSITION"
            node.sdo[0x607A].raw = inc(10.0)
            node.controlword = 0x0F                           # homing() left bit 4 set
            node.controlword = 0x1F
            assert wait_until(node, lambda: node.statusword & (1 << 12))
            node.controlword = 0x0F
            assert wait_until(node, lambda: node.statusword & (1 << 10))
            assert abs(drives.positions[0] - math.radians(10.0)) < math.radians(0.01)
