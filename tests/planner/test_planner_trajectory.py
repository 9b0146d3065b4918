"""Trajectory: sampling at any time, .txt (paper's Step 5) and CSV export, chunked writing."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from controller.planner import FINE, MoveL, SourceRef, TrajectoryWriter, Zone, concatenate
from controller.planner.trajectory import derivatives

from planner_helpers import cart


@pytest.fixture(scope="module")
def program(robot, q_start):
    src = [SourceRef("demo.prg", 3 + k, 3, f"MOVL P{k + 1}") for k in range(3)]
    return [MoveL(target=cart(robot, q_start, dy=60), speed=0.2, zone=FINE, source=src[0]),
            MoveL(target=cart(robot, q_start, dy=60, dz=60), speed=0.2, zone=Zone(0.01),
                  source=src[1]),
            MoveL(target=cart(robot, q_start, dz=60), speed=0.2, source=src[2])]


def test_sample_at_any_time(planner, program, q_start):
    traj = planner.plan(program, q_start)
    q, qd = traj.sample(traj.t[10:20])
    assert np.allclose(q, traj.q[10:20], atol=1e-12)
    assert np.allclose(qd, traj.qd[10:20], atol=1e-12)
    mid, _ = traj.sample(traj.t[10] + 0.5 * traj.period)
    lo, hi = np.minimum(traj.q[10], traj.q[11]), np.maximum(traj.q[10], traj.q[11])
    assert np.all(mid >= lo - 1e-6) and np.all(mid <= hi + 1e-6)
    end, v_end = traj.sample(traj.t[-1] + 5.0)          # the robot holds the end
    assert np.allclose(end, traj.q[-1])


def test_write_txt_step5(tmp_path, planner, program, q_start):
    traj = planner.plan(program, q_start)
    path = traj.write_txt(tmp_path / "traj.txt")
    lines = path.read_text().splitlines()
    header = [ln for ln in lines if ln.startswith("#")]
    assert any("units" in h and "deg" in h and "mm" in h for h in header)
    assert "t[s]" in header[-1] and "q1[deg]" in header[-1] and "line" in header[-1]
    data = np.loadtxt(path)
    assert data.shape == (len(traj), 14)
    assert np.allclose(data[:, 0], traj.t, atol=1e-4)
    assert np.allclose(data[:, 1:7], np.degrees(traj.q), atol=1e-6)
    assert np.allclose(data[:, 7:10], traj.tcp[:, :3, 3] * 1e3, atol=1e-4)
    assert set(data[:, 13].astype(int)) == {3, 4, 5}     # the program lines


def test_write_csv(tmp_path, planner, program, q_start):
    traj = planner.plan(program, q_start)
    path = traj.write_csv(tmp_path / "traj.csv")
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(traj)
    k = len(traj) // 2
    assert float(rows[k]["qd3_deg_s"]) == pytest.approx(np.degrees(traj.qd[k, 2]), abs=1e-6)
    assert rows[k]["instruction"].startswith("MOVL P")


def test_chunks_equal_the_whole(tmp_path, planner, program, q_start):
    chunks = list(planner.iter_plan(program, q_start))
    assert len(chunks) == 2                      # FINE after the first move; the rest blends
    whole = planner.plan(program, q_start)
    assert np.allclose(concatenate(chunks).q, whole.q)
    with TrajectoryWriter(tmp_path / "chunked.txt") as w:
        n = w.write_all(planner.iter_plan(program, q_start))
    whole.write_txt(tmp_path / "whole.txt")
    assert n == len(whole)
    assert np.allclose(np.loadtxt(tmp_path / "chunked.txt"), np.loadtxt(tmp_path / "whole.txt"))


def test_writer_is_atomic(tmp_path, planner, program, q_start):
    target = tmp_path / "keep.txt"
    target.write_text("old\n")
    with pytest.raises(RuntimeError):
        with TrajectoryWriter(target) as w:
            w.write(planner.plan(program[:1], q_start))
            raise RuntimeError("planning failed half way")
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["keep.txt"]


def test_derivatives_of_a_cubic():
    """Central differences of q = 2 t³ (with the neighbouring samples given): exact up to h²."""
    h = 0.004
    t = np.arange(-3, 53) * h
    q = np.repeat((2.0 * t ** 3)[:, None], 6, axis=1)
    qd, qdd, jerk = derivatives(q[3:-3], h, before=q[:3], after=q[-3:])
    tt = t[3:-3]
    assert np.allclose(qd[:, 0], 6 * tt ** 2 + 2 * h * h, atol=1e-12)
    assert np.allclose(qdd[:, 0], 12 * tt, atol=1e-9)
    assert np.allclose(jerk[:, 0], 12.0, atol=1e-6)


def test_requests_from_a_generator_and_nothing_to_do(robot, planner, program, q_start):
    chunks = list(planner.iter_plan((r for r in program), q_start))
    assert len(chunks) == 2 and chunks[1].t[0] == pytest.approx(chunks[0].t[-1])
    still = planner.plan([], q_start)
    assert len(still) == 1 and np.allclose(still.q[0], q_start)
