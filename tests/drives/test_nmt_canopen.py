"""Network management through canopen's public API: node guarding, heartbeat, store/restore,
identity and device name."""

from __future__ import annotations

import json

import canopen
import pytest

from controller.drives import emulate_drives
from controller.fieldbus import EDS_PATH
from tests.drives.canopen_user import user_network, wait_until


def test_node_guarding_detects_a_silenced_drive(robot, channel):
    with emulate_drives(robot, channel=channel) as drives:
        with user_network(channel, str(EDS_PATH), node_ids=(2,), sync=False) as (network, nodes):
            node = nodes[2]
            node.sdo[0x1017].raw = 0                         # no heartbeat: node guarding
            node.nmt.start_node_guarding(0.02)
            assert node.nmt.wait_for_heartbeat(0.5) == "OPERATIONAL"
            drives.faults.silence(2)
            with pytest.raises(canopen.nmt.NmtError):
                node.nmt.wait_for_heartbeat(0.3)
            drives.faults.silence(2, on=False)
            assert node.nmt.wait_for_heartbeat(0.5) == "OPERATIONAL"
            node.nmt.stop_node_guarding()


def test_life_guarding_faults_an_enabled_drive_whose_master_went_quiet(robot, channel):
    with emulate_drives(robot, channel=channel) as drives:
        with user_network(channel, str(EDS_PATH), node_ids=(3,)) as (network, nodes):
            node = nodes[3]
            node.sdo[0x1017].raw = 0
            node.sdo[0x100C].raw = 20                         # guard time 20 ms
            node.sdo[0x100D].raw = 3                          # life time 60 ms
            node.op_mode = "PROFILED POSITION"
            node.state = "OPERATION ENABLED"
            node.nmt.start_node_guarding(0.02)
            node.nmt.wait_for_heartbeat(0.5)
            node.nmt.stop_node_guarding()
            emcy = node.emcy.wait(0x8130, timeout=2.0)
            assert emcy is not None and emcy.code == 0x8130
            assert wait_until(node, lambda: node.state == "FAULT")
            assert node.sdo[0x603F].raw == 0x8130


def test_heartbeat_producer(robot, channel):
    with emulate_drives(robot, channel=channel):
        with user_network(channel, str(EDS_PATH), node_ids=(1,), sync=False) as (network, nodes):
            nodes[1].sdo[0x1017].raw = 20
            assert nodes[1].nmt.wait_for_heartbeat(0.5) == "OPERATIONAL"


def test_the_heartbeat_comes_from_the_drive_alone(robot, channel):
    """A write to 0x1017 sets the drive's own producer; canopen's NMT slave must not start a
    second, wall-clock heartbeat timer beside it (that would double the rate)."""
    import time
    with emulate_drives(robot, channel=channel):
        with user_network(channel, str(EDS_PATH), node_ids=(1,), sync=False) as (network, nodes):
            nodes[1].sdo[0x1017].raw = 20
            assert nodes[1].nmt.wait_for_heartbeat(0.5) == "OPERATIONAL"
            seen = []
            network.subscribe(0x701, lambda can_id, data, timestamp: seen.append(time.monotonic()))
            deadline = time.monotonic() + 10.0
            while len(seen) < 21 and time.monotonic() < deadline:
                time.sleep(0.01)
            network.unsubscribe(0x701)
            assert len(seen) >= 21, "the drive keeps producing heartbeats"
            gaps = sorted(b - a for a, b in zip(seen, seen[1:]))
            # one producer: gaps of about 20 ms (longer on a loaded machine, never many short);
            # a second timer beside it would halve the typical gap
            assert gaps[len(gaps) // 2] > 0.015, f"median gap {gaps[len(gaps) // 2] * 1e3:.1f} ms"


def test_identity_and_device_name(robot, channel):
    with emulate_drives(robot, channel=channel):
        with user_network(channel, str(EDS_PATH), node_ids=(5,), sync=False) as (network, nodes):
            node = nodes[5]
            assert node.sdo[0x1008].raw == "SR4C servo drive (emulated)"
            assert node.sdo[0x1018][1].raw == 0xABC
            assert node.sdo[0x1018][2].raw == 0x5234
            assert node.sdo[0x1018][4].raw == 0x1005          # serial: 0x1000 + node id
            assert node.sdo[0x1000].raw & 0xFFFF == 402       # device profile CiA 402


def configure(node):
    node.sdo[0x6081].raw = 123456
    node.sdo[0x605A].raw = 6
    node.sdo[0x1017].raw = 75
    node.tpdo[3].clear()
    node.tpdo[3].add_variable(0x60FD)
    node.tpdo[3].trans_type = 1
    node.tpdo[3].enabled = True
    node.tpdo[3].save()


def settings(node):
    """Three parameters and whether TPDO 3 maps 0x60FD alone."""
    return (node.sdo[0x6081].raw, node.sdo[0x605A].raw, node.sdo[0x1017].raw,
            node.sdo[0x1A02][0].raw == 1 and node.sdo[0x1A02][1].raw == 0x60FD0020)


def reset_and_wait(network, node, timeout: float = 5.0) -> None:
    """NMT reset of ``node`` and its boot-up, listened for before the reset is sent (canopen's
    ``wait_for_bootup`` starts listening only when called, and a fast drive answers before)."""
    import threading

    booted = threading.Event()

    def on_heartbeat(can_id, data, timestamp):
        if data and data[0] == 0:
            booted.set()

    network.subscribe(0x700 + node.id, on_heartbeat)
    try:
        node.nmt.state = "RESET"
        assert booted.wait(timeout), f"no boot-up from node {node.id} within {timeout:g} s after the reset"
    finally:
        network.unsubscribe(0x700 + node.id, on_heartbeat)


def test_parameters_survive_a_store_and_a_restart(robot, channel, tmp_path):
    folder = tmp_path / "eeprom"
    with emulate_drives(robot, channel=channel, parameter_dir=folder):
        with user_network(channel, str(EDS_PATH), node_ids=(4,), sync=False) as (network, nodes):
            node = nodes[4]
            reset_and_wait(network, node)
            factory = settings(node)
            configure(node)
            configured = settings(node)
            assert configured != factory
            reset_and_wait(network, node)                     # not stored: lost on reset
            assert settings(node) == factory
            configure(node)
            node.store()                                      # 0x1010:1 = "save"
            reset_and_wait(network, node)
            assert settings(node) == configured
    stored = json.loads((folder / "node-4.json").read_text())
    assert stored["format"] == 1 and "6081:00" in stored["objects"]
    with emulate_drives(robot, channel=channel, parameter_dir=folder):   # power off and on
        with user_network(channel, str(EDS_PATH), node_ids=(4,), sync=False, configure=False) as (network, nodes):
            node = nodes[4]
            assert settings(node) == configured
            node.restore()                                    # 0x1011:1 = "load": factory from the next reset
            assert settings(node) == configured
            reset_and_wait(network, node)
            assert settings(node) == factory
    assert not (folder / "node-4.json").exists()


def test_store_needs_the_signature(robot, channel, tmp_path):
    with emulate_drives(robot, channel=channel, parameter_dir=tmp_path):
        with user_network(channel, str(EDS_PATH), node_ids=(1,), sync=False) as (network, nodes):
            with pytest.raises(canopen.SdoAbortedError, match="0x08000020|[Dd]ata cannot be"):
                nodes[1].sdo.download(0x1010, 1, b"SAVE")
            assert nodes[1].sdo[0x1010][1].raw == 1           # stores on command
            assert not list(tmp_path.iterdir())


def test_a_damaged_parameter_file_is_ignored_with_a_warning(robot, channel, tmp_path, caplog):
    (tmp_path / "node-1.json").write_text("{not json")
    with emulate_drives(robot, channel=channel, parameter_dir=tmp_path):
        with user_network(channel, str(EDS_PATH), node_ids=(1,), sync=False) as (network, nodes):
            assert nodes[1].sdo[0x605A].raw == 2              # factory value
    assert "node-1.json" in caplog.text and "factory values" in caplog.text
