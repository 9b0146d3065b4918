"""The measured path of a run is taken with the program's tool, also for the cycles before its
first motion (on the realtime clock the run starts while its first steps are being planned)."""

from __future__ import annotations

import itertools
import os
import shutil
from pathlib import Path

import numpy as np

from controller.runtime import VirtualController
from controller.runtime.service.run_to_end import run_to_end
from controller.runtime.kernel.recorder import measured_tcp
from controller.runtime.service.summary import path_deviation

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
_channels = itertools.count()


def test_cycles_before_the_first_motion_take_its_tool(tmp_path):
    for f in (p for p in PROGRAMS.iterdir() if p.is_file()):   # not programs/demos/
        shutil.copy(f, tmp_path / f.name)
    c = VirtualController(clock="lockstep", programs_dir=tmp_path, cell_file=tmp_path / "cell.yaml",
                          channel=f"rt-rec-{os.getpid()}-{next(_channels)}",
                          drive_options={"plant": "inertia"})     # what is recorded, not the plant
    try:
        summary, plan = run_to_end(c, "pick_place", timeout=600)      # TOOL GRIPPER: 100 mm out
        assert summary.result == "done" and summary.max_deviation < 1e-4
        arrays = c.kernel_call("recording")["arrays"]
        # 25 cycles "running" at the start position before the first segment executes, as a
        # realtime run has them while the service plans
        n = 25
        lead = {k: np.concatenate([np.repeat(np.asarray(v)[:1], n, axis=0), np.asarray(v)]) for k, v in arrays.items()}
        lead["segment"][:n] = -1
        lead["sample"][:n] = -1
        lead["state"][:n] = "running"
        moving = np.isin(lead["state"], ["running", "held"])
        measured = measured_tcp(c.robot, c.trajectories, lead, moving)[:, :3, 3]
        assert path_deviation(measured, plan.tcp[:, :3, 3]).max() < 1e-4    # not the tool's 100 mm
    finally:
        c.shutdown()
