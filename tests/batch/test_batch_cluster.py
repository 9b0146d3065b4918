"""A batch on a local cluster of two worker processes gives what single runs give, also when a
worker is killed in the middle; every server of the cluster listens on loopback.

The shipped programs used are the two short ones (lemniscate 8.9 s, pick_place 13.7 s of cycle
time): palletise and cell take 30 s and 51 s of cycle time each, 4 more minutes of CPU for the
eight more jobs, beyond the test suite's budget; they run through the same code. For the same
reason these jobs run on the inertia plant (``--plant inertia``, about half the CPU per cycle of
the default dynamics plant, which tests/batch/test_batch_outcomes.py's jobs run on).
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
from pathlib import Path
from urllib.parse import urlparse

import psutil
import pytest

from controller.batch import RunSettings, find_programs, make_jobs, run_batch
from controller.batch.adapter import bus_log_digest, run_job
from controller.cli import main

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
SHORT = [PROGRAMS / "lemniscate.prg", PROGRAMS / "pick_place.prg"]
AXES = {"override": [80.0, 100.0], "payload": [None, (4.0, 0.0, 0.0, 60.0)], "plant": ["inertia"]}


@pytest.fixture(scope="module")
def jobs():
    return make_jobs(find_programs([str(p) for p in SHORT]), AXES, RunSettings())


@pytest.fixture(scope="module")
def batch(client, jobs):
    return run_batch(jobs, cache_dir=None, client=client)


def _controller_run(program: Path, override: float, log: Path) -> str:
    """``controller run PROGRAM --override X --plant inertia --bus-log LOG``; its stdout."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["run", str(program), "--override", f"{override:g}", "--plant", "inertia",
                     "--bus-log", str(log)]) == 0
    return out.getvalue()


def test_batch_equals_single_runs(batch, jobs, tmp_path):
    assert [r.outcome for r in batch.results] == ["done"] * len(jobs)
    assert len({r.worker for r in batch.results}) == 2          # both workers ran jobs
    for job, result in zip(jobs, batch.results):
        assert result.job == job.name
        if job.variant["payload"] is None:   # what controller run can give: the same bus log, byte for byte
            log = tmp_path / f"{Path(job.program).stem}-{job.variant['override']:g}.log"
            printed = _controller_run(Path(job.program), job.variant["override"], log)
            assert bus_log_digest(log) == result.bus_log_sha256, job.name
            assert f"cycle time       {result.cycle_time:.3f} s" in printed
            assert f"{result.max_deviation:.4f} mm" in printed
        else:                                # a payload: the same job run alone in this process
            alone = run_job(job, result.key)
            assert alone.facts() == result.facts(), job.name
    by_name = {r.job: r for r in batch.results}
    lem = [r for r in batch.results if "lemniscate" in r.job]
    assert {r.cycle_time for r in lem if r.variant["override"] == 100.0} == {8.872}
    slow = [r for r in lem if r.variant["override"] == 80.0]
    assert all(r.cycle_time > 8.872 for r in slow)
    # the payload shows in the torques the run needs, not in the inertia plant's bus traffic
    empty = by_name[f"{SHORT[0]} [payload=0kg,override=100,plant=inertia]"]
    loaded = by_name[f"{SHORT[0]} [payload=4kg@0:0:60,override=100,plant=inertia]"]
    assert max(loaded.torque_share) > max(empty.torque_share)
    assert all(r.instructions and r.following_error and r.bus_log_sha256 for r in batch.results)


def test_a_worker_killed_mid_batch_changes_nothing(client, jobs, batch):
    pids = client.run(os.getpid)                                  # {worker address: pid}
    killed: list[str] = []

    def kill_one_busy_worker(_result) -> None:
        if killed:
            return
        busy = [w for w, tasks in client.processing().items() if tasks and w in pids]
        if busy:
            killed.append(busy[0])
            os.kill(pids[busy[0]], signal.SIGKILL)

    # two jobs of different length on two workers: when the first ends, the other is mid-run
    subset = [j for j in jobs if "lemniscate" in j.name and j.variant["payload"] is None]
    assert len({j.variant["override"] for j in subset}) == 2
    again = run_batch(subset, cache_dir=None, client=client, on_result=kill_one_busy_worker)
    assert killed, "no worker was busy after the first job"
    expected = {r.job: r.facts() for r in batch.results}
    assert [r.facts() for r in again.results] == [expected[j.name] for j in subset]
    client.wait_for_workers(2, timeout=120)                      # the nanny started a new one


def _loopback(address: str) -> bool:
    return urlparse(address).hostname == "127.0.0.1"


def test_every_server_listens_on_loopback(client, batch):
    info = client.scheduler_info()
    assert _loopback(info["address"])
    assert info["workers"] and all(_loopback(w) for w in info["workers"])
    assert all(_loopback(w["nanny"]) for w in info["workers"].values())
    me = psutil.Process()
    listening = [c.laddr.ip for p in [me, *me.children(recursive=True)]
                 for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN]
    assert listening and set(listening) == {"127.0.0.1"}
