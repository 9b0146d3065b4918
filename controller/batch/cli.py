"""``controller batch``: programs × variants, each a lockstep run, on Dask; reports for CI.

Exit code 0 when every job passed and nothing got worse against ``--baseline``; 1 when a job
failed or regressed (each one named on stdout); 2 for a command line that cannot work. Output
files are checked before any job runs.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from controller.cli_support import PERIOD_HELP, UsageError, finite_float, parse_period
from controller.errors import ControllerError
from controller.outputs import check_writable

#: Longest controller-time timeout of one run [s] (as controller run's).
MAX_TIMEOUT = 86400.0


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/robot-cell/batch`` (``~/.cache/robot-cell/batch``)."""
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "robot-cell" / "batch"


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "batch", help="run programs x variants (robot, payload, override, plant) on Dask, lockstep; "
                      "JUnit XML, a report, a baseline check")
    p.add_argument("programs", nargs="*", metavar="PROGRAM|FOLDER",
                   help="program files, program names in ./programs, or folders (default: ./programs)")
    p.add_argument("--robot", metavar="A,B", help="robot names or robot files (default: sr4c)")
    p.add_argument("--payload", metavar="M[:X:Y:Z],...",
                   help="payloads on the flange: kg, centre of gravity in mm (0: none), as LOAD")
    p.add_argument("--override", metavar="P,...", help="speed overrides in %% (1-100; default 100)")
    p.add_argument("--plant", metavar="NAME,...", help="emulated drives' plant: inertia, dynamics")
    p.add_argument("--cell", metavar="FILE", help="cell file for every job (default: cell.yaml beside each program)")
    p.add_argument("--no-cell", action="store_true", help="no simulated peripherals")
    p.add_argument("--period", default="4ms", help=PERIOD_HELP)
    p.add_argument("--timeout", type=finite_float, default=3600.0,
                   help="controller seconds a run may take (a WAIT nothing answers; default 3600)")
    p.add_argument("--time-limit", type=finite_float, default=None, metavar="S",
                   help="wall seconds one job may take before it is ended (default 1800)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: the CPU count)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster (tcp://host:8786)")
    p.add_argument("--retries", type=int, default=None, metavar="N",
                   help="retries of a job whose task raised (default 2)")
    p.add_argument("--junit", metavar="FILE", help="write JUnit XML (one testcase per job)")
    p.add_argument("--report", metavar="DIR", help="write results.json, summary.md/.html and a plot")
    p.add_argument("--baseline", metavar="FILE", help="an earlier batch's results.json to compare with")
    p.add_argument("--slower", default="5%", metavar="SHARE",
                   help="cycle time growth that fails against --baseline (default 5%%)")
    p.add_argument("--cache", metavar="DIR", help=f"result cache (default {default_cache_dir()})")
    p.add_argument("--no-cache", action="store_true", help="run every job, store nothing")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=_batch)


def _settings(args: argparse.Namespace):
    from controller.batch.variants import RunSettings

    if not 0.0 < args.timeout <= MAX_TIMEOUT:
        raise ControllerError(f"--timeout {args.timeout:g}: give 0 < seconds <= {MAX_TIMEOUT:g}")
    return RunSettings(timeout=float(args.timeout), period=parse_period(args.period))


def _print_outcome(outcome, comparison) -> None:
    for r in outcome.results:
        figure = f"{r.cycle_time:8.3f} s" if r.cycle_time is not None else "       - s"
        cached = " (cached)" if r.cached else ""
        print(f"{r.outcome:8} {figure}  {r.job}{cached}" + (f": {r.headline}" if r.headline else ""))
    if comparison is not None:
        for reg in comparison.regressions:
            print(f"baseline {reg}")
    failed = len(outcome.failed)
    worse = len(comparison.regressions) if comparison is not None else 0
    print(f"batch: {len(outcome.results)} jobs, {len(outcome.results) - failed} passed, {failed} failed, "
          f"{outcome.cached} from the cache, {outcome.ran} ran in {outcome.wall_time:.1f} s"
          + (f"; {worse} regressions against the baseline" if comparison is not None else ""))


def _batch(args: argparse.Namespace) -> int:
    from controller.batch import adapter, baseline as bl
    from controller.batch.execution import (DEFAULT_RETRIES, DEFAULT_TIME_LIMIT, check_address,
                                            check_time_limit, check_workers)
    from controller.batch.jobs import find_programs, make_jobs
    from controller.batch.junit import write_junit
    from controller.batch.report import write_report
    from controller.batch.runner import run_batch
    from controller.batch.variants import AXES, parse_axis

    try:                   # a command line that cannot work is a usage error (exit 2), as for every command
        base = _settings(args)
        axes = {a.name: parse_axis(a.name, getattr(args, a.name)) for a in AXES if a.name != "robot"}
        slower = bl.parse_share(args.slower)
        workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
        if args.scheduler is not None and args.workers is not None:
            raise ControllerError("--workers and --scheduler: the cluster at --scheduler has its own workers; "
                                  "give one of them")
        check_workers(workers)
        time_limit = check_time_limit(args.time_limit if args.time_limit is not None else DEFAULT_TIME_LIMIT)
        if args.scheduler is not None:
            check_address(args.scheduler)
        retries = DEFAULT_RETRIES if args.retries is None else args.retries
        if not 0 <= retries <= 10:
            raise ControllerError(f"--retries {retries}: give 0 to 10")
        if args.cache is not None and args.no_cache:
            raise ControllerError("--cache and --no-cache contradict each other; give one")
    except ControllerError as exc:
        raise UsageError(str(exc)) from None
    # a robot that is not there is the machine's state, not the command line's (as controller run)
    axes = {a.name: axes[a.name] if a.name in axes else parse_axis(a.name, getattr(args, a.name)) for a in AXES}
    if args.report:
        check_writable(args.report, "--report", folder=True)
    if args.junit:
        check_writable(args.junit, "--junit")
    previous = bl.load_baseline(args.baseline) if args.baseline else None
    if args.cell is not None:
        adapter.check_cell_file(args.cell)
    jobs = make_jobs(find_programs(args.programs), axes, base, cell=args.cell, no_cell=args.no_cell)
    for cell in {j.bundle.cell[0] for j in jobs if j.bundle.cell is not None}:
        adapter.check_cell_file(cell)       # file:line: what to write, before anything runs
    cache = None if args.no_cache else (args.cache or default_cache_dir())
    outcome = run_batch(jobs, cache_dir=cache, workers=workers, scheduler=args.scheduler,
                        time_limit=time_limit, retries=retries,
                        progress=not args.quiet)
    comparison = bl.compare(outcome.results, previous, slower) if previous is not None else None
    if args.junit:
        write_junit(args.junit, outcome.results)
    if args.report:
        write_report(args.report, outcome.results, comparison)
    _print_outcome(outcome, comparison)
    sys.stdout.flush()
    return 1 if outcome.failed or (comparison is not None and comparison.failed) else 0
