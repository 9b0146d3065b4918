"""tests/drives' profile-position, profile-velocity and homing tests against ``controller drives``
running in a process of its own, the canopen master here connected over loopback with
python-can's socketcand interface: what a master in another process (another language) gets.

One drives process serves the module (it is started with ``--socketcand 0`` and waited for at
most 120 s, and always stopped after the module); each test connects a fresh canopen Network.
"""

from __future__ import annotations

import math
import os

import pytest

from controller.canbridge.process import DrivesProcess
from controller.errors import BusTimeoutError
from controller.robot import load_robot
from tests.drives.canopen_user import user_network, value, wait_until
from tests.drives.test_homing_canopen import HOME_OFFSET, IPR, POSITIVE_SWITCH, home_node, inc
from tests.drives.test_modes_canopen import ACK, TARGET_REACHED, enable
# the in-process suite's own tests, collected here with this module's `user` (the other process)
from tests.drives.test_modes_canopen import test_profile_position_move_with_the_set_point_handshake  # noqa: F401
from tests.drives.test_modes_canopen import test_profile_velocity_reaches_its_target_velocity  # noqa: F401

ATTAINED, HOMING_ERROR = 1 << 12, 1 << 13


@pytest.fixture(scope="module")
def drives_process(tmp_path_factory):
    parameters = tmp_path_factory.mktemp("drive-parameters")
    with DrivesProcess("--parameter-dir", str(parameters), timeout=120.0) as process:
        yield process
    assert process.shutdown() == 0, process.output()            # it ended on Ctrl-C, cleanly


@pytest.fixture(scope="module")
def robot():
    return load_robot("sr4c")


@pytest.fixture
def user(drives_process):
    """Node 1 (J1) of the other process, as tests/drives' ``user`` gives it: (node, drives); the
    drives themselves are out of reach there (None): only the bus crosses."""
    with user_network(drives_process.channel, drives_process.eds,
                      bus=drives_process.bus_options()) as (network, nodes):
        yield nodes[1], None


def test_a_process_that_cannot_start_says_why(tmp_path):
    with pytest.raises(BusTimeoutError, match=r"ended \(exit code 1\) before serving its bus(.|\n)*3 node ids given"):
        DrivesProcess("--nodes", "1-3", "--parameter-dir", str(tmp_path))


def test_the_process_serves_the_drives_bus_on_loopback(drives_process):
    assert drives_process.host == "127.0.0.1" and drives_process.port > 0
    assert drives_process.channel == "drives" and drives_process.eds.endswith(".eds")


@pytest.mark.parametrize("method", [19, 20])
def test_homing_on_the_home_switch_ends_at_home(user, method):
    node, _ = user
    start, home = POSITIVE_SWITCH[method]                      # (home: the switch's edge, 0 deg)
    enable(node, "PROFILED POSITION")                          # to the method's start first
    node.controlword = 0x0F                                    # (a homing before left bit 4 set)
    node.sdo[0x607A].raw = inc(start)
    node.controlword = 0x1F
    assert wait_until(node, lambda: node.statusword & ACK)
    node.controlword = 0x0F
    assert wait_until(node, lambda: node.statusword & TARGET_REACHED and not node.statusword & ACK)
    assert abs(value(node, 0x6064) - inc(start)) <= node.sdo[0x6067].raw
    ok, status = home_node(node, method)
    assert ok and status & ATTAINED and not status & HOMING_ERROR
    assert abs(value(node, 0x6064) - HOME_OFFSET) < math.radians(0.01) * IPR


@pytest.mark.socketcan
@pytest.mark.skipif(not os.path.exists("/sys/class/net/vcan0"), reason="no vcan0 SocketCAN interface")
def test_profile_position_over_socketcan_vcan0_from_another_process(robot, tmp_path):
    """Where Linux has vcan, the drives' process and the master share vcan0 directly."""
    with DrivesProcess("--interface", "socketcan", "--channel", "vcan0", "--parameter-dir", str(tmp_path),
                       timeout=120.0) as drives:
        vcan0 = {"interface": "socketcan", "channel": "vcan0"}
        with user_network("vcan0", drives.eds, bus=vcan0) as (network, nodes):
            test_profile_position_move_with_the_set_point_handshake((nodes[1], None), robot)
