"""Benchmark of ``controller batch``: jobs per second on 1 and 2 local workers, and what a job
costs over a bare ``controller run`` of the same program.

Prints one JSON object; every figure in wall seconds and, robust to other work on the same
cores, in CPU seconds (``cpu_s``: this process's, and in the cluster the workers' own):

- ``bare_controller_run``: the peer, measured in the same run: ``controller run
  programs/lemniscate.prg`` called in this (warm) process, best of N, with and without
  ``--bus-log`` (writing the log is part of every job: its digest); ``fresh_process_s`` the same
  as a new process (``python -m controller run``: interpreter and imports included);
- ``job_in_process``: the batch's job of that program (:func:`controller.batch.adapter.run_job`:
  its files written to a folder of its own, the bus log and its digest, the torque shares), best
  of N, and its overhead over the bare run; the same job at 50 % override (a longer cycle)
  splits a job into ``fixed`` + ``per_controller_s`` x cycle time (docs/batch.md's table);
- ``workers_1``, ``workers_2``: ``--jobs`` copies of that job (no cache) on a local cluster of
  1 and 2 worker processes, timed from submission to the last result on a cluster whose workers
  have run one job each (imports done): ``jobs_per_s``, ``s_per_job``, the workers' CPU per
  job, the cluster's start-up; ``speedup_2_over_1`` (target >= 1.7) and the per-job overhead of
  the batch over the bare run on 1 worker;
- ``load_average``: the 1-minute load before and after: above the core count, other work
  shares the cores and the wall figures (the 2-worker one most) say more about it than about
  the batch; the CPU figures do not depend on it much.

Every run is on the inertia plant (``--plant inertia``: :data:`PLANT`), the figures of docs/batch.md.

Usage: ``python tests/benchmarks/bench_batch.py [--jobs 8] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil

from controller.batch import RunSettings, find_programs, make_jobs, run_batch
from controller.batch.adapter import run_job
from controller.batch.execution import dask_client
from controller.cli import main

ROOT = Path(__file__).resolve().parents[2]
PROGRAM = ROOT / "programs" / "lemniscate.prg"
#: The plant of every run here (docs/batch.md's figures are of this one)
PLANT = "inertia"


def bare_run(*options: str) -> None:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        if main(["run", str(PROGRAM), "--plant", PLANT, *options]) != 0:
            raise SystemExit(f"controller run {PROGRAM} failed:\n{out.getvalue()}")


def best(fn, repeats: int) -> dict:
    """Smallest wall and CPU seconds of ``repeats`` calls (this process, all its threads)."""
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return {"s": round(min(wall), 3), "cpu_s": round(min(cpu), 3)}


def _worker_cpu() -> float:
    times = psutil.Process().cpu_times()
    return times.user + times.system


def cluster_rate(workers: int, jobs: list) -> dict:
    t0 = time.perf_counter()
    with dask_client(workers=workers) as client:
        client.wait_for_workers(workers, timeout=300)
        startup = time.perf_counter() - t0
        run_batch(jobs[:workers], cache_dir=None, client=client)      # warm: every worker imports once
        cpu0 = sum(client.run(_worker_cpu).values())
        t1 = time.perf_counter()
        outcome = run_batch(jobs, cache_dir=None, client=client)
        wall = time.perf_counter() - t1
        cpu = sum(client.run(_worker_cpu).values()) - cpu0
    digests = {r.bus_log_sha256 for r in outcome.results}
    assert all(r.passed for r in outcome.results) and len(digests) == 1, "the copies must agree"
    return {"workers": workers, "jobs": len(jobs), "wall_s": round(wall, 3),
            "jobs_per_s": round(len(jobs) / wall, 4), "s_per_job": round(wall / len(jobs), 3),
            "worker_cpu_s_per_job": round(cpu / len(jobs), 3), "cluster_startup_s": round(startup, 3),
            "workers_used": len({r.worker for r in outcome.results})}


def main_bench() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    load0 = os.getloadavg()[0]
    (job,) = make_jobs(find_programs([str(PROGRAM)]), {"plant": [PLANT]}, RunSettings())
    (slow,) = make_jobs(find_programs([str(PROGRAM)]), {"override": [50.0], "plant": [PLANT]}, RunSettings())
    bare_run()                                   # imports, first-use caches
    bare = best(bare_run, args.repeats)
    with tempfile.TemporaryDirectory() as tmp:
        logged = best(lambda: bare_run("--bus-log", str(Path(tmp) / "bus.log")), args.repeats)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "controller", "run", str(PROGRAM), "--plant", PLANT], check=True,
                   cwd=ROOT, stdout=subprocess.DEVNULL, env={**os.environ, "PYTHONPATH": str(ROOT)})
    cold = time.perf_counter() - t0
    cycle, slow_cycle = run_job(job).cycle_time, run_job(slow).cycle_time
    in_process = best(lambda: run_job(job), args.repeats)
    in_process_slow = best(lambda: run_job(slow), args.repeats)
    split = {}
    for unit in ("s", "cpu_s"):
        per = (in_process_slow[unit] - in_process[unit]) / (slow_cycle - cycle)
        split[unit] = {"per_controller_s": round(per, 4), "fixed": round(in_process[unit] - per * cycle, 3)}
    one = cluster_rate(1, [job] * args.jobs)
    two = cluster_rate(2, [job] * args.jobs)
    print(json.dumps({
        "program": str(PROGRAM.relative_to(ROOT)), "cycle_time_s": cycle,
        "bare_controller_run": {"warm": bare, "warm_with_bus_log": logged, "fresh_process_s": round(cold, 3)},
        "job_in_process": {**in_process, "overhead_over_bare_s": round(in_process["s"] - bare["s"], 3),
                           "overhead_over_bare_cpu_s": round(in_process["cpu_s"] - bare["cpu_s"], 3),
                           "override_50": {**in_process_slow, "cycle_time_s": slow_cycle}, "split": split},
        "workers_1": one, "workers_2": two,
        "speedup_2_over_1": round(two["jobs_per_s"] / one["jobs_per_s"], 3), "target_speedup": 1.7,
        "overhead_per_job_s": round(one["s_per_job"] - bare["s"], 3),
        "overhead_per_job_cpu_s": round(one["worker_cpu_s_per_job"] - bare["cpu_s"], 3),
        "cpu_count": os.cpu_count(), "load_average": [round(load0, 2), round(os.getloadavg()[0], 2)],
    }, indent=1))


if __name__ == "__main__":
    main_bench()
