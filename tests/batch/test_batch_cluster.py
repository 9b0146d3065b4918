"""A batch on a local cluster of two worker processes gives what single runs give, also when a
worker is killed in the middle; every server of the cluster listens on loopback.

Every shipped program (``programs/*.prg``: lemniscate, pick_place, palletise and cell, which
CALLs two of them) × 2 overrides × 2 payloads, 16 jobs, each compared with the same job run
alone in this process. Kept cheap (measured: about 35 s of CPU for the 16 alone-runs, as
much again for the batch, 2.7 times less than at the default period) three ways, none of which
changes what is compared: the runs use the longest
interpolation period (16 ms: a quarter of the default 4 ms's cycles) and the inertia plant
(about half the CPU per cycle of the default dynamics plant, which
tests/batch/test_batch_outcomes.py's jobs run on), and the alone-runs go on in this process while
the cluster's two workers run the batch (the three processes share the machine's cores).
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from urllib.parse import urlparse

import psutil
import pytest

from controller.batch import RunSettings, find_programs, make_jobs, run_batch
from controller.batch.adapter import bus_log_digest, run_job
from controller.batch.cache import job_key, product_version
from controller.cli import main

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
SHIPPED = {"lemniscate", "pick_place", "palletise", "cell"}
AXES = {"override": [80.0, 100.0], "payload": [None, (4.0, 0.0, 0.0, 60.0)], "plant": ["inertia"]}
PERIOD = "16ms"
SETTINGS = RunSettings(period=0.016)


@pytest.fixture(scope="module")
def jobs():
    return make_jobs(find_programs([str(PROGRAMS)]), AXES, SETTINGS)


def _controller_run(program: Path, override: float, log: Path) -> str:
    """``controller run PROGRAM --override X --plant inertia --period 16ms --bus-log LOG``; its
    stdout."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["run", str(program), "--override", f"{override:g}", "--plant", "inertia",
                     "--period", PERIOD, "--bus-log", str(log)]) == 0
    return out.getvalue()


def _alone(job, folder: Path):
    """``job`` alone in this process: ``controller run`` (its printout and its bus log's digest)
    where that command can give the job (no payload: it has no payload option), else the job's
    run (:func:`run_job`) outside any batch."""
    if job.variant["payload"] is None:
        log = folder / f"{Path(job.program).stem}-{job.variant['override']:g}.log"
        return _controller_run(Path(job.program), job.variant["override"], log), bus_log_digest(log)
    return run_job(job, job_key(job, product_version()))


@pytest.fixture(scope="module")
def runs(client, jobs, tmp_path_factory):
    """The batch on the cluster and, at the same time, each of its jobs alone in this process."""
    folder = tmp_path_factory.mktemp("alone")
    with ThreadPoolExecutor(1) as pool:
        batch = pool.submit(run_batch, jobs, cache_dir=None, client=client)
        alone = {job.name: _alone(job, folder) for job in jobs}
        return batch.result(), alone


@pytest.fixture(scope="module")
def batch(runs):
    return runs[0]


def test_batch_equals_single_runs(runs, jobs):
    batch, alone = runs
    assert {Path(j.program).stem for j in jobs} == SHIPPED and len(jobs) == 16
    assert [r.outcome for r in batch.results] == ["done"] * len(jobs)
    assert len({r.worker for r in batch.results}) == 2          # both workers ran jobs
    for job, result in zip(jobs, batch.results):
        assert result.job == job.name
        if job.variant["payload"] is None:   # what controller run gives: the same bus log, byte for byte
            printed, digest = alone[job.name]
            assert digest == result.bus_log_sha256, job.name
            assert f"cycle time       {result.cycle_time:.3f} s" in printed, job.name
            assert f"{result.max_deviation:.4f} mm" in printed, job.name
        else:                                # a payload: the same job run alone in this process
            assert alone[job.name].facts() == result.facts(), job.name
    by_name = {r.job: r for r in batch.results}
    lem = [r for r in batch.results if "lemniscate" in r.job]
    assert {r.cycle_time for r in lem if r.variant["override"] == 100.0} == {8.848}
    slow = [r for r in lem if r.variant["override"] == 80.0]
    assert all(r.cycle_time > 8.848 for r in slow)
    # the payload shows in the torques the run needs, not in the inertia plant's bus traffic
    lemniscate = PROGRAMS / "lemniscate.prg"
    empty = by_name[f"{lemniscate} [payload=0kg,override=100,plant=inertia]"]
    loaded = by_name[f"{lemniscate} [payload=4kg@0:0:60,override=100,plant=inertia]"]
    assert max(loaded.torque_share) > max(empty.torque_share)
    assert all(r.instructions and r.following_error and r.bus_log_sha256 for r in batch.results)
    # cell CALLs pick_place and palletise: its instruction times name their files
    cell = by_name[f"{PROGRAMS / 'cell.prg'} [payload=0kg,override=100,plant=inertia]"]
    assert {Path(i["file"]).name for i in cell.instructions} == {"cell.prg", "pick_place.prg", "palletise.prg"}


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

    # a short job and a long one on two workers: when the short one ends, the other is mid-run
    subset = [j for j in jobs if j.variant["payload"] is None and (
              ("lemniscate" in j.name and j.variant["override"] == 100.0)
              or ("cell" in j.name and j.variant["override"] == 80.0))]
    assert len(subset) == 2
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
