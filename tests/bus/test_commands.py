"""``controller bus``: load table, a lockstep demo with its log, and the log dump."""

from __future__ import annotations

from controller.bus.frames import describe_frame
from controller.cli import main


def test_bus_load_table_marks_what_does_not_fit(capsys):
    assert main(["bus", "load", "1", "4"]) == 0
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if "ms" in line and "%" in line]
    assert lines[0].split()[0] == "1" and lines[0].endswith("NO")
    assert lines[1].split()[0] == "4" and lines[1].endswith("yes")


def test_bus_demo_writes_a_log_that_dump_reads(capsys, tmp_path):
    log = tmp_path / "demo.log"
    assert main(["bus", "demo", "--cycles", "50", "--log", str(log)]) == 0
    out = capsys.readouterr().out
    assert "50 cycles of 4 ms" in out and "OPERATION ENABLED" in out and "J6" in out
    assert main(["bus", "dump", str(log), "--limit", "3"]) == 0
    dump = capsys.readouterr().out.splitlines()
    assert len(dump) == 3
    assert "NMT reset node -> all nodes" in dump[0]
    assert "heartbeat node 1: boot-up" in dump[1]


def test_bus_dump_of_a_missing_file_says_what_to_give(capsys, tmp_path):
    assert main(["bus", "dump", str(tmp_path / "nope.log")]) == 1
    assert "cannot read bus log" in capsys.readouterr().err


def test_frames_are_described_in_canopen_terms():
    assert describe_frame(0x080, b"") == "SYNC"
    assert describe_frame(0x183, bytes.fromhex("371200010000")) == \
        "TPDO1 node 3: OPERATION ENABLED (0x1237) position 256"
    assert describe_frame(0x085, bytes.fromhex("0573810000000000")).startswith(
        "EMCY node 5: 0x7305 incremental encoder 1 fault")
    assert describe_frame(0x202, bytes.fromhex("0F0000000000")) == \
        "RPDO1 node 2: controlword 0x000F (enable operation) target 0"
    assert describe_frame(0x601, bytes.fromhex("2F60600008000000")) == "SDO request to node 1: download 0x6060:0"
