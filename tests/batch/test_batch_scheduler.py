"""``controller batch --scheduler ADDRESS`` on a cluster started apart from it, as a team starts
one (docs/batch.md): a ``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1, each a
command of its own. The batch's results there equal the same jobs run here, alone, in this
process; the scheduler and its workers are ended at the end, whatever happened."""

from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import urlparse

import pytest

from controller.batch import RunSettings, find_programs, make_jobs
from controller.batch.adapter import run_job
from controller.batch.cache import job_key, product_version
from controller.batch.results import load_results
from controller.cli import main

#: Longest wait for the scheduler to write its address and for the workers to join it [s].
START_UP = 120.0
SHORT = """PROGRAM short
  MOVJ HOME VJ=60% FINE
  MOVL P1 V=400mm/s FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  P1 = JOINT(-15, 20, -10, 0, 40, 0)
"""
OPTIONS = ["--plant", "inertia", "--period", "16ms", "--override", "100"]


def _start(log: Path, *args: str) -> subprocess.Popen:
    """A Dask command (``python -m distributed.cli.dask_scheduler`` ...) as a process group of its
    own, so that it and the processes it starts (a worker's nanny starts the worker) are ended
    together; its output goes to ``log`` (a pipe nobody reads would fill and stop it)."""
    with log.open("wb") as out:
        return subprocess.Popen([sys.executable, "-m", *args], stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)


def _end(process: subprocess.Popen) -> None:
    """End ``process`` and its group: SIGTERM, then SIGKILL after 10 s."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(10.0)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait(10.0)
    with contextlib.suppress(ProcessLookupError):   # what it started and left behind
        os.killpg(process.pid, signal.SIGKILL)


def _address(scheduler_file: Path, scheduler: subprocess.Popen, log: Path) -> str:
    """The address the scheduler wrote (it chose a free port), within START_UP seconds."""
    deadline = time.monotonic() + START_UP
    while time.monotonic() < deadline:
        if scheduler.poll() is not None:
            pytest.fail(f"dask scheduler ended ({scheduler.returncode}): {log.read_text()[-2000:]}")
        with contextlib.suppress(FileNotFoundError, json.JSONDecodeError):
            return json.loads(scheduler_file.read_text())["address"]
        time.sleep(0.2)
    pytest.fail(f"dask scheduler wrote no address within {START_UP:g} s")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and two single-thread workers, separate processes, all on 127.0.0.1."""
    folder = tmp_path_factory.mktemp("scheduler")
    started = [_start(folder / "scheduler.log", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                      "--port", "0", "--no-dashboard", "--scheduler-file", str(folder / "scheduler.json"),
                      "--idle-timeout", "600")]          # a scheduler left behind ends itself
    try:
        address = _address(folder / "scheduler.json", started[0], folder / "scheduler.log")
        for i in range(2):                                 # workers end when their scheduler is gone
            started.append(_start(folder / f"worker{i}.log", "distributed.cli.dask_worker", address,
                                  "--host", "127.0.0.1", "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                                  "--death-timeout", "60"))
        from distributed import Client

        with Client(address, timeout=START_UP) as client:
            client.wait_for_workers(2, timeout=START_UP)
            yield address, client
    finally:
        for process in reversed(started):
            _end(process)


def test_a_batch_on_a_separately_started_scheduler_equals_the_local_runs(cluster, folder, tmp_path):
    address, client = cluster
    assert urlparse(address).hostname == "127.0.0.1" and urlparse(address).port not in (None, 0, 8786)
    (tmp_path / "short.prg").write_text(SHORT)
    (tmp_path / "good.prg").write_text((folder / "good.prg").read_text())
    programs = [str(tmp_path / "good.prg"), str(tmp_path / "short.prg")]
    report = tmp_path / "report"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["batch", *programs, *OPTIONS, "--scheduler", address, "--no-cache", "--quiet",
                     "--report", str(report)])
    assert code == 0, out.getvalue()
    remote = load_results((report / "results.json").read_text(), "results.json")
    workers = client.scheduler_info()["workers"]
    assert len(remote) == 2 and {r.worker for r in remote} <= set(workers)
    assert all(urlparse(w).hostname == "127.0.0.1" and urlparse(info["nanny"]).hostname == "127.0.0.1"
               for w, info in workers.items())
    # the same jobs alone in this process: the same results, bus log digests first
    jobs = make_jobs(find_programs(programs), {"override": [100.0], "plant": ["inertia"]}, RunSettings(period=0.016))
    local = [run_job(job, job_key(job, product_version())) for job in jobs]
    assert [r.outcome for r in local] == ["done", "done"]
    assert [r.bus_log_sha256 for r in remote] == [r.bus_log_sha256 for r in local]
    assert [r.facts() for r in remote] == [r.facts() for r in local]
