"""The torque feed-forward as a user sees it: the lemniscate with a 4 kg payload on the dynamics
plant follows its path much closer with the controller's model torque sent as 0x60B2 than
without, where the drives' velocity-loop integrators have to build that torque out of a
following error."""

from __future__ import annotations

import itertools
import os
from pathlib import Path

import numpy as np

from controller.robot.dynamics import Payload
from controller.runtime import VirtualController
from controller.runtime.service.run_to_end import run_to_end

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
PAYLOAD = Payload.of(4.0, (0.0, 0.0, 0.06))
_channels = itertools.count()


def lemniscate_with_payload(folder: Path) -> Path:
    """``programs/lemniscate.prg`` with ``LOAD(4, 0, 0, 60)`` as its first instruction."""
    folder.mkdir(exist_ok=True)
    lines = (PROGRAMS / "lemniscate.prg").read_text(encoding="utf-8").split("\n")
    at = next(i for i, line in enumerate(lines) if line.upper().startswith("PROGRAM "))
    lines.insert(at + 1, "  LOAD(4, 0, 0, 60)")
    (folder / "lemniscate.prg").write_text("\n".join(lines), encoding="utf-8")
    return folder


def run(folder: Path, feedforward: bool):
    c = VirtualController(clock="lockstep", programs_dir=folder,
                          channel=f"rt-ff-{os.getpid()}-{next(_channels)}",
                          drive_options={"plant": "dynamics", "payload": PAYLOAD})
    try:
        kernel = c.port.kernel
        kernel.send_feedforward = feedforward
        kernel.handle("set_load", {"mass": 4.0, "cx": 0.0, "cy": 0.0, "cz": 60.0})
        summary, _ = run_to_end(c, "lemniscate", timeout=600)
        assert summary.result == "done", (summary.message, summary.alarms)
        return summary
    finally:
        c.shutdown()


def test_the_torque_feed_forward_keeps_the_4_kg_lemniscate_on_its_path(tmp_path):
    folder = lemniscate_with_payload(tmp_path / "p")
    with_ff = run(folder, True)
    without = run(folder, False)
    assert with_ff.max_deviation < 1e-4                       # < 0.1 mm
    # without it every axis lags by a clear factor more, and so does the path
    ratio = without.max_following_error / with_ff.max_following_error
    assert np.all(ratio > 3.0), (np.degrees(with_ff.max_following_error),
                                 np.degrees(without.max_following_error))
    assert without.max_deviation > 3.0 * with_ff.max_deviation, (with_ff.max_deviation, without.max_deviation)
