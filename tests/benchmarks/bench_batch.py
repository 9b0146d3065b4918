"""Benchmark of ``controller batch``: jobs per second on 1 and 2 local workers, and what a job
costs over a bare ``controller run`` of the same program.

Prints one JSON object:

- ``bare_controller_run``: the peer, measured in the same run: ``controller run
  programs/lemniscate.prg`` called in this (warm) process, best of N (the run alone: cabinet,
  lockstep run, summary), the same with ``--bus-log`` (writing the log is part of every
  job: its digest), and the same as a fresh process (``python -m controller run``: the
  interpreter and imports included, what a shell loop over programs pays per program);
  ``lockstep_run_alone_s`` is the run without the cabinet's start (the summary's wall time),
  ``wall_per_controller_s`` that per second of the program's cycle time;
- ``job_in_process``: the batch's job of the same program (:func:`controller.batch.adapter.run_job`:
  the files written to a folder of its own, the bus log and its sha256, the torque shares), best
  of N, and its overhead over the warm bare run;
- ``workers_1``, ``workers_2``: a batch of ``--jobs`` copies of that job (no cache) on a local
  cluster of 1 and 2 worker processes, timed from submission to the last result on a cluster
  whose workers have run one job already (imports done); ``jobs_per_s``, ``s_per_job`` and the
  cluster's start-up; ``speedup_2_over_1`` (target >= 1.7) and the per-job overhead of the
  batch over the warm bare run on 1 worker (``overhead_per_job_s``).
- ``load_average``: the machine's 1-minute load before and after (other work on the same cores
  makes the 2-worker figure lower: compare it with the core count).

Usage: ``python tests/benchmarks/bench_batch.py [--jobs 8] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from controller.batch import RunSettings, find_programs, make_jobs, run_batch
from controller.batch.adapter import run_job
from controller.batch.execution import dask_client
from controller.cli import main

ROOT = Path(__file__).resolve().parents[2]
PROGRAM = ROOT / "programs" / "lemniscate.prg"


def bare_run(*options: str) -> float:
    """``controller run PROGRAM``; the wall seconds of the lockstep run alone (its summary's)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        if main(["run", str(PROGRAM), *options]) != 0:
            raise SystemExit(f"controller run {PROGRAM} failed:\n{out.getvalue()}")
    match = re.search(r"; ([0-9.]+) s wall,", out.getvalue())
    return float(match.group(1)) if match else float("nan")


def best(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def cluster_rate(workers: int, jobs: list) -> dict:
    t0 = time.perf_counter()
    with dask_client(workers=workers) as client:
        client.wait_for_workers(workers, timeout=300)
        startup = time.perf_counter() - t0
        run_batch(jobs[:workers], cache_dir=None, client=client)      # warm: every worker imports once
        t1 = time.perf_counter()
        outcome = run_batch(jobs, cache_dir=None, client=client)
        wall = time.perf_counter() - t1
    digests = {r.bus_log_sha256 for r in outcome.results}
    assert all(r.passed for r in outcome.results) and len(digests) == 1, "the copies must agree"
    return {"workers": workers, "jobs": len(jobs), "wall_s": round(wall, 3),
            "jobs_per_s": round(len(jobs) / wall, 4), "s_per_job": round(wall / len(jobs), 4),
            "cluster_startup_s": round(startup, 3),
            "workers_used": len({r.worker for r in outcome.results})}


def main_bench() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    load0 = os.getloadavg()[0]
    (job,) = make_jobs(find_programs([str(PROGRAM)]), {}, RunSettings())
    bare_run()                                   # imports, first-use caches
    bare = best(bare_run, args.repeats)
    run_alone = min(bare_run() for _ in range(args.repeats))
    with tempfile.TemporaryDirectory() as tmp:
        logged = best(lambda: bare_run("--bus-log", str(Path(tmp) / "bus.log")), args.repeats)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "controller", "run", str(PROGRAM)], check=True, cwd=ROOT,
                   stdout=subprocess.DEVNULL, env={**os.environ, "PYTHONPATH": str(ROOT)})
    cold = time.perf_counter() - t0
    result = run_job(job)
    in_process = best(lambda: run_job(job), args.repeats)
    jobs = [job] * args.jobs
    one = cluster_rate(1, jobs)
    two = cluster_rate(2, jobs)
    print(json.dumps({
        "program": str(PROGRAM.relative_to(ROOT)), "cycle_time_s": result.cycle_time,
        "bare_controller_run": {"warm_in_process_s": round(bare, 3), "fresh_process_s": round(cold, 3),
                                "warm_with_bus_log_s": round(logged, 3),
                                "lockstep_run_alone_s": round(run_alone, 3),
                                "wall_per_controller_s": round(run_alone / result.cycle_time, 4)},
        "job_in_process": {"s": round(in_process, 3), "overhead_over_bare_s": round(in_process - bare, 3)},
        "workers_1": one, "workers_2": two,
        "speedup_2_over_1": round(two["jobs_per_s"] / one["jobs_per_s"], 3), "target_speedup": 1.7,
        "overhead_per_job_s": round(one["s_per_job"] - bare, 3),
        "cpu_count": os.cpu_count(), "load_average": [round(load0, 2), round(os.getloadavg()[0], 2)],
    }, indent=1))


if __name__ == "__main__":
    main_bench()
