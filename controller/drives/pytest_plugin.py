"""pytest plugin: emulated CiA 402 drives for a test of your own CANopen master.

Installed with the package (entry point ``pytest11``: ``robot_cell_drives``), it gives every
test the fixture ``emulated_drives``: the robot's six drives (nodes 1..6) on a fresh
python-can ``virtual`` channel of that test alone, with their stored parameters in the test's
``tmp_path``. Connect your master to ``interface="virtual", channel=emulated_drives.channel``
and load ``emulated_drives.eds``::

    def test_my_master_enables_drive_1(emulated_drives):
        network = canopen.Network()
        network.connect(interface="virtual", channel=emulated_drives.channel)
        node = canopen.BaseNode402(1, emulated_drives.eds)
        network.add_node(node)
        ...

Options with the marker ``@pytest.mark.emulated_drives(robot="sr4c", node_ids=(1, 2, 3, 4, 5, 6),
start_position=..., bitrate=...)``. Fault injection through ``emulated_drives.faults``
(a :class:`~controller.fieldbus.faults.FaultInjector`): ``silence(node)``, ``drop(share, cob_ids)``,
``delay(share, periods, cob_ids)``, ``drive_fault(axis, "encoder" | "overcurrent" |
"following_error")`` (taken at the next SYNC). ``emulated_drives.events`` lists every NMT
and CiA 402 state change so far; ``emulated_drives[axis]`` is the drive itself.
"""

from __future__ import annotations

import itertools

import pytest

_channels = itertools.count()


def pytest_configure(config) -> None:
    config.addinivalue_line(
        "markers", "emulated_drives(robot='sr4c', node_ids=..., start_position=..., bitrate=...): "
                   "options of the emulated_drives fixture")


@pytest.fixture
def emulated_drives(request, tmp_path):
    """Emulated CiA 402 drives on a virtual CAN channel of this test: a StandaloneDrives."""
    from controller.drives.standalone import StandaloneDrives
    marker = request.node.get_closest_marker("emulated_drives")
    options = dict(marker.kwargs) if marker else {}
    robot = options.pop("robot", "sr4c")
    channel = f"emulated-drives-{next(_channels)}-{request.node.name}"
    options.setdefault("parameter_dir", tmp_path / "drive-parameters")
    with StandaloneDrives(robot, channel=channel, **options) as bench:
        yield bench
