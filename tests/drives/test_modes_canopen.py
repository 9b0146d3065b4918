"""Modes of operation, driven only through canopen's public master API (BaseNode402, PDOs)."""

from __future__ import annotations

import math

import pytest

from controller.drives import emulate_drives
from controller.fieldbus import EDS_PATH
from tests.drives.canopen_user import user_network, value, wait_until

TARGET_REACHED, ACK = 1 << 10, 1 << 12


@pytest.fixture
def user(robot, channel):
    """Node 1 (J1) enabled in OPERATION ENABLED by a canopen master: (node, drives)."""
    with emulate_drives(robot, channel=channel) as drives:
        with user_network(channel, str(EDS_PATH)) as (network, nodes):
            node = nodes[1]
            yield node, drives


def enable(node, mode):
    node.op_mode = mode
    assert node.op_mode == mode
    node.state = "OPERATION ENABLED"
    assert node.state == "OPERATION ENABLED"


def degrees_to_increments(robot, deg):
    joint = robot.joints[0]
    return round(math.radians(deg) * joint.encoder_increments * joint.gear_ratio / (2 * math.pi))


def test_supported_modes_and_switching_while_enabled(user):
    node, drives = user
    assert node.sdo[0x6502].raw == 0x3A5              # PP, PV, HM, CSP, CSV, CST
    assert node.is_op_mode_supported("PROFILED POSITION")
    assert not node.is_op_mode_supported("VELOCITY")
    enable(node, "PROFILED VELOCITY")
    for mode in ("PROFILED POSITION", "CYCLIC SYNCHRONOUS VELOCITY", "HOMING", "CYCLIC SYNCHRONOUS POSITION"):
        node.op_mode = mode
        assert node.op_mode == mode and node.state == "OPERATION ENABLED"
    with pytest.raises(Exception):
        node.sdo[0x6060].raw = 2


def test_profile_position_move_with_the_set_point_handshake(user, robot):
    node, drives = user
    enable(node, "PROFILED POSITION")
    start = value(node, 0x6064)
    target = start + degrees_to_increments(robot, 5.0)
    node.sdo[0x607A].raw = target
    node.controlword = 0x1F                                   # enable + new set-point
    assert wait_until(node, lambda: node.statusword & ACK)    # set-point acknowledged
    node.controlword = 0x0F
    assert wait_until(node, lambda: not node.statusword & ACK)
    assert wait_until(node, lambda: node.statusword & TARGET_REACHED)
    window = node.sdo[0x6067].raw
    assert abs(value(node, 0x6064) - target) <= window
    assert abs(node.sdo[0x6064].raw - target) <= window


def test_change_set_immediately_mid_move_ends_at_the_new_target(user, robot):
    node, drives = user
    enable(node, "PROFILED POSITION")
    start = value(node, 0x6064)
    first = start + degrees_to_increments(robot, 20.0)
    second = start + degrees_to_increments(robot, 8.0)
    node.sdo[0x607A].raw = first
    node.controlword = 0x1F
    assert wait_until(node, lambda: node.statusword & ACK)
    node.controlword = 0x0F
    quarter = start + degrees_to_increments(robot, 4.0)
    assert wait_until(node, lambda: value(node, 0x6064) > quarter)     # under way
    assert not node.statusword & TARGET_REACHED
    node.sdo[0x607A].raw = second
    node.controlword = 0x3F                                   # new set-point, change immediately
    assert wait_until(node, lambda: node.statusword & ACK)
    node.controlword = 0x0F
    seen = []
    assert wait_until(node, lambda: seen.append(value(node, 0x6064)) or node.statusword & TARGET_REACHED)
    assert abs(value(node, 0x6064) - second) <= node.sdo[0x6067].raw
    # it turned back before the first target: braking from full speed overshoots 8 deg a little
    assert max(seen) < start + degrees_to_increments(robot, 14.0)


def test_relative_set_point_adds_to_the_preceding_target(user, robot):
    node, drives = user
    enable(node, "PROFILED POSITION")
    start = value(node, 0x6064)
    step = degrees_to_increments(robot, 2.0)
    for k in (1, 2):
        node.sdo[0x607A].raw = step
        node.controlword = 0x5F                               # relative new set-point
        assert wait_until(node, lambda: node.statusword & ACK)
        node.controlword = 0x4F
        assert wait_until(node, lambda: node.statusword & TARGET_REACHED and not node.statusword & ACK)
    assert abs(value(node, 0x6064) - (start + 2 * step)) <= node.sdo[0x6067].raw


def test_profile_velocity_reaches_its_target_velocity(user, robot):
    node, drives = user
    enable(node, "PROFILED VELOCITY")
    v = degrees_to_increments(robot, 30.0)                    # 30 deg/s
    node.sdo[0x60FF].raw = v
    assert wait_until(node, lambda: node.statusword & TARGET_REACHED and value(node, 0x606C) > v / 2)
    assert abs(value(node, 0x606C) - v) <= node.sdo[0x606D].raw
    assert not node.statusword & (1 << 12)                    # speed is not 0
    node.sdo[0x60FF].raw = 0
    assert wait_until(node, lambda: node.statusword & (1 << 12))   # speed = 0 after the ramp


def test_cyclic_synchronous_velocity_with_offset(user, robot):
    node, drives = user
    enable(node, "CYCLIC SYNCHRONOUS VELOCITY")
    v = degrees_to_increments(robot, 10.0)
    node.sdo[0x60FF].raw = v
    node.sdo[0x60B1].raw = v // 2                             # velocity offset adds
    window = degrees_to_increments(robot, 0.2)
    assert wait_until(node, lambda: abs(value(node, 0x606C) - 1.5 * v) < window)


def test_cyclic_synchronous_torque_with_offset(user, robot):
    node, drives = user
    enable(node, "CYCLIC SYNCHRONOUS TORQUE")
    node.sdo[0x6071].raw = 100                                # 10 % of rated
    node.sdo[0x60B2].raw = 50                                 # + 5 %
    assert wait_until(node, lambda: abs(value(node, 0x6077) - 150) <= 2)
    assert value(node, 0x606C) > 0                            # the torque accelerates the axis
    node.sdo[0x6071].raw = -50
    assert wait_until(node, lambda: abs(value(node, 0x6077)) <= 2)   # -5 % + 5 %: no torque


def test_profile_position_over_pdos(robot, channel):
    """Controlword, target and mode in RPDOs, sent every SYNC period: BaseNode402 uses them."""
    with emulate_drives(robot, channel=channel) as drives:
        rpdos = {1: (0x6040, 0x607A), 2: (0x6060,)}
        with user_network(channel, str(EDS_PATH), node_ids=(2,), rpdos=rpdos) as (network, nodes):
            node = nodes[2]
            assert 0x6040 in node.rpdo_pointers and 0x6060 in node.rpdo_pointers
            node.op_mode = "PROFILED POSITION"                   # via RPDO 2, read back in TPDO 3
            node.state = "OPERATION ENABLED"                     # controlword via RPDO 1
            start = value(node, 0x6064)
            target = start - round(math.radians(3.0) * drives[2].increments_per_rad)
            node.rpdo[1]["Target position"].raw = target
            node.controlword = 0x1F
            assert wait_until(node, lambda: node.statusword & ACK)
            node.controlword = 0x0F
            assert wait_until(node, lambda: node.statusword & TARGET_REACHED and not node.statusword & ACK)
            assert abs(value(node, 0x6064) - target) <= node.sdo[0x6067].raw
