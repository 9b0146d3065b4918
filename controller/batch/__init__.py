"""``controller batch``: every program × every variant, each a lockstep run, on Dask.

Modules, one responsibility each: :mod:`~controller.batch.variants` (the variant axes),
:mod:`~controller.batch.jobs` (programs × variants, the files a run reads),
:mod:`~controller.batch.cache` (the key of a run, the results on disk),
:mod:`~controller.batch.adapter` (one job's run on the cabinet: the only module that uses
controller.runtime), :mod:`~controller.batch.execution` (Dask), :mod:`~controller.batch.runner`
(cache + Dask + progress), :mod:`~controller.batch.results`, :mod:`~controller.batch.junit`,
:mod:`~controller.batch.report`, :mod:`~controller.batch.baseline`,
:mod:`~controller.batch.progress` and :mod:`~controller.batch.cli`. docs/batch.md explains
the job model, the cache key and how it scales.
"""

from controller.batch.jobs import Job, find_programs, make_jobs
from controller.batch.results import JobResult
from controller.batch.runner import BatchOutcome, run_batch
from controller.batch.variants import RunSettings

__all__ = ["BatchOutcome", "Job", "JobResult", "RunSettings", "find_programs", "make_jobs", "run_batch"]
