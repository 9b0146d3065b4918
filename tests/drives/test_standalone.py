"""The drives alone: ``controller drives``, StandaloneDrives, and the pytest plugin."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import can
import canopen
import pytest

from controller.drives.standalone import StandaloneDrives, parse_nodes
from controller.drives.standalone_command import run
from controller.cli import main
from controller.errors import BusConfigError

ROOT = Path(__file__).resolve().parents[2]


def test_node_lists():
    assert parse_nodes("1-6") == (1, 2, 3, 4, 5, 6)
    assert parse_nodes("1,2,5-8") == (1, 2, 5, 6, 7, 8)
    for bad in ("0-5", "1-200", "a", "3-1", "1,1"):
        with pytest.raises(BusConfigError, match="--nodes"):
            parse_nodes(bad)


def test_the_command_needs_one_node_per_joint(capsys):
    assert main(["drives", "--nodes", "1-3", "--seconds", "0.1"]) == 1
    assert "needs one per joint (6)" in capsys.readouterr().err


def test_the_command_prints_each_nmt_and_state_change_and_logs_the_bus(channel, tmp_path, capsys):
    log = tmp_path / "drives.log"
    args = argparse.Namespace(nodes="21-26", interface="virtual", channel=channel, robot="sr4c",
                              bus_log=str(log), bitrate=1_000_000, parameter_dir=str(tmp_path),
                              seconds=0.0)
    stop = threading.Event()
    thread = threading.Thread(target=run, args=(args, stop))
    with can.Bus(interface="virtual", channel=channel) as watcher:
        thread.start()
        end = time.monotonic() + 30.0                     # the drives power up: boot-up of node 26
        booted = False
        while time.monotonic() < end and not booted:
            msg = watcher.recv(0.1)
            booted = msg is not None and msg.arbitration_id == 0x71A
        assert booted, "the standalone drives sent no boot-up within 30 s"
    try:
        network = canopen.Network()
        network.connect(interface="virtual", channel=channel)
        try:
            node = canopen.BaseNode402(23, str(ROOT / "controller" / "fieldbus" / "sr4c_drive.eds"))
            node.sdo.RESPONSE_TIMEOUT = 2.0           # patient: the test machine may be busy
            node.TIMEOUT_SWITCH_STATE_SINGLE, node.TIMEOUT_SWITCH_STATE_FINAL = 2.0, 4.0
            network.add_node(node)
            network.nmt.state = "OPERATIONAL"
            node.setup_402_state_machine(read_pdos=False)
            node.state = "OPERATION ENABLED"
        finally:
            network.disconnect()
    finally:
        stop.set()
        thread.join(5.0)
    out = capsys.readouterr().out
    assert "6 emulated CiA 402 drives of SR4C (nodes 21, 22, 23, 24, 25, 26)" in out
    assert "node 23 (axis 3): NMT PRE-OPERATIONAL -> OPERATIONAL" in out
    for change in ("SWITCH ON DISABLED -> READY TO SWITCH ON", "READY TO SWITCH ON -> SWITCHED ON",
                   "SWITCHED ON -> OPERATION ENABLED"):
        assert f"node 23 (axis 3): CiA 402 {change}" in out
    ids = {msg.arbitration_id for msg in can.LogReader(log)}
    assert {0x000, 0x617, 0x597} <= ids                  # NMT, SDO request and answer


def test_python_api_reports_events_and_injects_faults(channel, tmp_path):
    seen = []
    with StandaloneDrives("sr4c", channel=channel, on_event=seen.append, parameter_dir=tmp_path) as bench:
        with can.Bus(interface="virtual", channel=channel) as bus:
            bus.send(can.Message(arbitration_id=0x000, data=[0x81, 2], is_extended_id=False))
            bench.faults.silence(3)
            bus.send(can.Message(arbitration_id=0x000, data=[0x81, 3], is_extended_id=False))
            frames = []
            end = time.monotonic() + 1.0
            while time.monotonic() < end and len(seen) < 4:
                if (msg := bus.recv(0.05)) is not None:
                    frames.append(msg.arbitration_id)
    assert [(e.node, e.what, e.new) for e in seen] == [
        (2, "nmt", "INITIALISING"), (2, "nmt", "PRE-OPERATIONAL"),
        (3, "nmt", "INITIALISING"), (3, "nmt", "PRE-OPERATIONAL")]
    assert 0x702 in frames and 0x703 not in frames       # node 3 is silenced: no boot-up heard


USER_TEST = '''
import canopen
import pytest


def test_my_master_homes_drive_1(emulated_drives):
    network = canopen.Network()
    network.connect(interface="virtual", channel=emulated_drives.channel)
    node = canopen.BaseNode402(1, emulated_drives.eds)
    network.add_node(node)
    node.setup_402_state_machine(read_pdos=False)
    network.sync.start(0.004)                 # the drives step at each SYNC
    node.sdo[0x6098].raw = 35                 # homing on the current position
    assert node.homing(timeout=5)
    assert node.state == "OPERATION ENABLED"
    network.sync.stop(); network.disconnect()


@pytest.mark.emulated_drives(node_ids=(11, 12, 13, 14, 15, 16))
def test_a_silenced_drive_does_not_answer(emulated_drives):
    network = canopen.Network()
    network.connect(interface="virtual", channel=emulated_drives.channel)
    node = network.add_node(12, emulated_drives.eds)
    assert node.sdo[0x1018][1].raw == 0xABC
    emulated_drives.faults.silence(12)
    with pytest.raises(canopen.SdoCommunicationError):
        node.sdo[0x1018][1].raw
    network.disconnect()
'''
# the user's own conftest: patient SDO time-outs on a busy test machine
USER_CONFTEST = """\
import canopen
import canopen.sdo.client
canopen.sdo.client.SdoClient.RESPONSE_TIMEOUT = 2.0
canopen.BaseNode402.TIMEOUT_SWITCH_OP_MODE = canopen.BaseNode402.TIMEOUT_SWITCH_STATE_SINGLE = 2.0
canopen.BaseNode402.TIMEOUT_SWITCH_STATE_FINAL = 4.0
canopen.BaseNode402.TIMEOUT_CHECK_TPDO = 1.0
"""


def readme_example() -> str:
    """The pytest example of README.md's last section."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    return text.split("```python\n")[-1].split("```")[0]


def test_the_pytest_plugin_gives_a_users_suite_emulated_drives(tmp_path):
    (tmp_path / "test_user_master.py").write_text(textwrap.dedent(USER_TEST))
    (tmp_path / "conftest.py").write_text(USER_CONFTEST)
    env = dict(os.environ, PYTHONPATH=str(ROOT), PYTEST_DISABLE_PLUGIN_AUTOLOAD="1",
               XDG_STATE_HOME=str(tmp_path / "state"))
    result = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "controller.drives.pytest_plugin",
                             "-p", "no:cacheprovider", "test_user_master.py"],
                            cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "2 passed" in result.stdout


def test_the_readme_example_is_the_one_tested_here():
    example = readme_example()
    assert "def test_my_master_homes_drive_1(emulated_drives):" in example
    body = example.split("def test_my_master_homes_drive_1")[1]
    assert body in USER_TEST
    assert len(example.strip().splitlines()) <= 14


@pytest.mark.parametrize("argv, words", [
    (["--seconds", "nan"], "--seconds nan"), (["--seconds", "-1"], "--seconds -1"),
    (["--bitrate", "0"], "--bitrate 0"), (["--bitrate", "-500"], "--bitrate -500"),
    (["--parameter-dir", "/proc/x"], "--parameter-dir /proc/x: cannot be written"),
])
def test_a_command_line_that_cannot_work_exits_2_before_the_drives_start(capsys, argv, words):
    assert main(["drives", *argv]) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1, err
