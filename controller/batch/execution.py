"""Running jobs on Dask: a local cluster on this machine, or an existing one by its address.

Each job is one Dask task in a worker *process* (``processes=True``, one thread per worker: a
lockstep run is one busy thread, and each run gets its own interpreter). What Dask gives:

- a worker that dies (killed, out of memory, its machine gone) loses nothing: the scheduler
  runs its tasks again on another worker (up to ``distributed.scheduler.allowed-failures``
  deaths per task, then the job is an ``error`` naming that); a task that raises (a bug, a
  full disk) is retried ``retries`` times (``Client.submit(retries=)``);
- a job that does not end within its wall-clock ``time_limit`` is reported ``timeout`` by its
  task, which stops waiting for it; the client then restarts that worker
  (``Client.restart_workers``), which ends the hung run with its process.

The local cluster listens on 127.0.0.1 only (scheduler, nannies, workers) and has no
dashboard. ``--scheduler tcp://host:8786`` connects to a cluster a team runs (docs/batch.md).
"""

from __future__ import annotations

import logging
import queue
import threading
import uuid
from contextlib import contextmanager
from typing import Callable, Iterator

from controller.batch.jobs import Job
from controller.batch.results import JobResult
from controller.errors import ControllerError

#: Longest wall time one job may take by default [s].
DEFAULT_TIME_LIMIT = 1800.0
#: Retries of a job whose task raised (Client.submit(retries=)).
DEFAULT_RETRIES = 2
#: How often the caller hears of progress while nothing finishes [s].
POLL = 0.5


def run_job_task(job: Job, key: str, time_limit: float) -> JobResult:
    """In a worker: run ``job`` (:func:`controller.batch.adapter.run_job`) in a thread of this
    process and wait at most ``time_limit`` wall seconds for it."""
    from distributed import get_worker

    from controller.batch.adapter import run_job

    worker = get_worker().address
    box: dict = {}

    def target() -> None:
        try:
            box["result"] = run_job(job, key)
        except BaseException as exc:   # handed to the task, which raises it (Dask retries)
            box["error"] = exc

    thread = threading.Thread(target=target, name=f"batch job {key[:12]}", daemon=True)
    thread.start()
    thread.join(time_limit)
    if thread.is_alive():
        return JobResult(job=job.name, program=job.program, variant=dict(job.variant), key=key,
                         outcome="timeout", result="timeout", worker=worker, wall_time=time_limit,
                         message=f"did not end within its time limit of {time_limit:g} s (wall "
                                 "clock); ended with its worker process; give a larger --time-limit "
                                 "if it needs longer")
    if "error" in box:
        raise box["error"]
    result = box["result"]
    result.worker = worker
    return result


def check_address(address: str) -> str:
    """A scheduler address (``tcp://host:8786``, ``tls://...``), or a ControllerError saying so."""
    if not isinstance(address, str) or len(address) > 256 or "://" not in address:
        raise ControllerError(f"--scheduler {address!r}: give the scheduler's address, as in "
                              "tcp://scheduler-host:8786")
    return address


def check_time_limit(seconds: float) -> float:
    if not 0.0 < seconds <= 7 * 86400:
        raise ControllerError(f"--time-limit {seconds:g}: give 0 < seconds <= 604800 (a week)")
    return float(seconds)


def check_workers(workers: int) -> int:
    if not 1 <= int(workers) <= 256:
        raise ControllerError(f"--workers {workers}: give 1 to 256 local worker processes")
    return int(workers)


@contextmanager
def dask_client(workers: int = 2, scheduler: str | None = None) -> Iterator:
    """A ``distributed.Client``: on a new local cluster of ``workers`` processes on 127.0.0.1,
    or connected to ``scheduler``; closed (and the local cluster shut down) on exit."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(check_address(scheduler), timeout=30)
        except OSError as exc:
            raise ControllerError(f"--scheduler {scheduler}: cannot connect ({exc}); is the scheduler "
                                  "running (dask scheduler) and reachable from here?") from None
        try:
            yield client
        finally:
            client.close()
        return
    with LocalCluster(n_workers=check_workers(workers), threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0", scheduler_port=0, silence_logs=logging.ERROR) as cluster:
        with Client(cluster) as client:
            yield client


def _failure(job: Job, key: str, exc: BaseException) -> JobResult:
    from distributed import KilledWorker

    if isinstance(exc, KilledWorker):
        why = ("its worker died each time it ran it (killed, out of memory, or the run crashed "
               "its process); run it alone with controller run to see why")
    else:
        why = (f"internal error: {type(exc).__name__}: {exc} (this is a bug: please report it "
               "with the program)")
    return JobResult(job=job.name, program=job.program, variant=dict(job.variant), key=key,
                     outcome="error", result="error", message=why)


def execute(client, jobs: list[tuple[Job, str]], time_limit: float = DEFAULT_TIME_LIMIT,
            retries: int = DEFAULT_RETRIES, on_result: Callable[[JobResult], None] | None = None,
            on_poll: Callable[[int], None] | None = None) -> list[JobResult]:
    """Run ``jobs`` ((job, cache key) pairs) on ``client``; results in the order of ``jobs``.

    ``on_result(result)`` is called as each job finishes, ``on_poll(running)`` at least every
    :data:`POLL` seconds with how many jobs run now (at most one per worker thread).
    """
    check_time_limit(time_limit)
    batch = uuid.uuid4().hex[:12]   # task keys of their own: a key seen before would give its old result
    futures = {client.submit(run_job_task, job, key, float(time_limit), key=f"robot-cell-job-{batch}-{i}",
                             pure=False, retries=int(retries)): i
               for i, (job, key) in enumerate(jobs)}
    results: list[JobResult | None] = [None] * len(jobs)
    finished: queue.Queue = queue.Queue()
    for future in futures:
        future.add_done_callback(finished.put)   # called in the client's thread
    pending = len(futures)
    while pending:
        try:
            batch = [finished.get(timeout=POLL)]
        except queue.Empty:
            batch = []
        while not finished.empty():
            batch.append(finished.get_nowait())
        pending -= len(batch)
        for future in batch:
            i = futures[future]
            job, key = jobs[i]
            try:
                result = future.result()
            except Exception as exc:
                result = _failure(job, key, exc)
            if result.outcome == "timeout" and result.worker:
                client.restart_workers([result.worker], raise_for_error=False)
            results[i] = result
            if on_result is not None:
                on_result(result)
        if on_poll is not None:
            slots = sum(client.nthreads().values()) if pending else 0
            on_poll(min(pending, slots))
    return [r for r in results if r is not None]
