"""Lockstep is deterministic: the same run twice gives the same bus log, byte for byte."""

from __future__ import annotations

import numpy as np

from controller.bus import CanopenMaster, FaultInjector
from controller.drives import emulate_drives


def run(robot, channel, path):
    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel, log=path, faults=FaultInjector(seed=3)) as master:
            master.start()
            master.faults.drop(0.1, cob_ids=[0x182, 0x284])
            master.faults.jitter_sync(0.0002)
            q0 = master.feedback.position.copy()
            for k in range(1, 120):
                master.cycle(q0 + np.radians(20) * np.sin(k * master.period * 3))
            master.faults.clear()
            master.faults.inject(5, "encoder")
            for _ in range(3):
                master.cycle(None)
            master.fault_reset()
            master.disable()


def test_two_lockstep_runs_give_byte_identical_candump_logs(robot, channel, tmp_path):
    a, b = tmp_path / "a.log", tmp_path / "b.log"
    run(robot, channel + "-a", a)
    run(robot, channel + "-b", b)
    data = a.read_bytes()
    assert data == b.read_bytes()
    lines = data.decode().splitlines()
    assert len(lines) > 2500
    assert any(" 085#0573" in line for line in lines)          # the EMCY 0x7305 of axis 5
    assert lines[0].startswith("(0.0") and lines[-1].endswith(" T")


def test_asc_logs_differ_only_in_their_date_lines(robot, channel, tmp_path):
    a, b = tmp_path / "a.asc", tmp_path / "b.asc"
    run(robot, channel + "-a", a)
    run(robot, channel + "-b", b)
    la, lb = a.read_text().splitlines(), b.read_text().splitlines()
    assert len(la) == len(lb)
    differing = [x for x, y in zip(la, lb) if x != y]
    assert all(x.startswith(("date ", "Begin Triggerblock")) for x in differing)
