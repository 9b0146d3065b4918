"""A batch from its jobs to their results: the cache first, Dask for the rest, progress shown.

``run_batch`` is what ``controller batch`` does between parsing its options and writing its
reports, and the Python entry point for tests and tools::

    from controller.batch import find_programs, make_jobs, run_batch, RunSettings
    jobs = make_jobs(find_programs(["programs"]), {"override": [50.0, 100.0]}, RunSettings())
    outcome = run_batch(jobs, cache_dir=".batch-cache", workers=2)
    outcome.results            # JobResult per job, in the order of jobs
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from controller.batch.cache import ResultCache, job_key, product_version
from controller.batch.execution import DEFAULT_RETRIES, DEFAULT_TIME_LIMIT, dask_client, execute
from controller.batch.jobs import Job
from controller.batch.progress import Progress, ProgressLine
from controller.batch.results import JobResult


@dataclass
class BatchOutcome:
    """``results`` per job (job order); ``ran`` the jobs that ran, ``cached`` the ones answered
    from the cache; ``wall_time`` [s] of the whole batch."""

    results: list[JobResult]
    ran: int
    cached: int
    wall_time: float

    @property
    def failed(self) -> list[JobResult]:
        return [r for r in self.results if not r.passed]


def run_batch(jobs: list[Job], cache_dir: str | Path | None = None, workers: int = 2,
              scheduler: str | None = None, client=None, time_limit: float = DEFAULT_TIME_LIMIT,
              retries: int = DEFAULT_RETRIES, progress: ProgressLine | bool = False,
              on_result: Callable[[JobResult], None] | None = None) -> BatchOutcome:
    """Run ``jobs``; a job whose key is in the cache (``cache_dir``; None: no cache) is not run.

    The jobs that run go to ``client`` (a ``distributed.Client`` the caller owns), else to
    ``scheduler``'s cluster, else to a new local cluster of ``workers`` processes.
    ``progress``: True shows the progress line on stderr, or give a :class:`ProgressLine`.
    """
    state = Progress(total=len(jobs))
    line = progress if isinstance(progress, ProgressLine) else ProgressLine(state, enabled=bool(progress))
    line.progress = state
    cache = ResultCache(cache_dir) if cache_dir is not None else None
    product = product_version()
    keys = [job_key(job, product) for job in jobs]
    results: list[JobResult | None] = [None] * len(jobs)
    todo: list[int] = []
    for i, (job, key) in enumerate(zip(jobs, keys)):
        hit = cache.get(key) if cache is not None else None
        if hit is None:
            todo.append(i)
            continue
        results[i] = replace(hit, job=job.name, program=job.program, variant=dict(hit.variant), cached=True)
        state.finished(hit.passed, cached=True)
    state.to_run = len(todo)
    line.show(force=True)

    def finished(result: JobResult) -> None:
        if cache is not None:
            cache.put(result)
        state.finished(result.passed)
        state.running = max(0, state.running - 1)
        line.show()
        if on_result is not None:
            on_result(result)

    def polled(running: int) -> None:
        state.running = running
        line.show()

    if todo:
        pairs = [(jobs[i], keys[i]) for i in todo]
        if client is not None:
            ran = execute(client, pairs, time_limit, retries, finished, polled)
        else:
            with dask_client(workers, scheduler) as own:
                ran = execute(own, pairs, time_limit, retries, finished, polled)
        for i, result in zip(todo, ran):
            results[i] = result
    line.close()
    return BatchOutcome([r for r in results if r is not None], ran=len(todo), cached=len(jobs) - len(todo),
                        wall_time=time.perf_counter() - state.started)
