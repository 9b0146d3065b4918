"""``controller experiment``: the seed paper's experiment from the command line."""

from __future__ import annotations

import argparse
import sys
import time

from controller.robot import load_robot

MM = 1e-3   # the CLI's mm and ms become SI here, once


def register(subparsers: argparse._SubParsersAction) -> None:
    exp = subparsers.add_parser(
        "experiment", help="reproduce the seed paper's experiments (trajectories, metrics, figures)")
    sub = exp.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    lem = sub.add_parser(
        "lemniscate", help="Section 5: the 316-vertex NURBS lemniscate vs the nine-point quintic "
                           "baseline and our continuous spline through the nine points")
    lem.add_argument("--out", required=True, metavar="DIR",
                     help="folder for the .txt trajectories, metrics.md/.json and PNG figures")
    lem.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    lem.add_argument("--period", type=float, default=4.0, metavar="MS",
                     help="interpolation period in ms, 1 to 16 (default 4)")
    lem.add_argument("--speed", type=float, default=100.0, metavar="MM_S",
                     help="programmed TCP speed in mm/s (default 100)")
    lem.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    lem.set_defaults(func=_run_lemniscate)


def _run_lemniscate(args: argparse.Namespace) -> int:
    from controller.planner.experiment import metrics_markdown, run_lemniscate

    if not 1.0 <= args.period <= 16.0:
        print(f"controller experiment lemniscate: error: --period must be 1 to 16 ms, "
              f"got {args.period:g}", file=sys.stderr)
        return 2
    if not args.speed > 0:
        print(f"controller experiment lemniscate: error: --speed must be > 0 mm/s, "
              f"got {args.speed:g}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    result = run_lemniscate(args.out, period=args.period * MM, speed=args.speed * MM,
                            robot=load_robot(args.robot), figures=not args.no_figures)
    print(metrics_markdown(result.metrics, args.period * MM, args.speed * MM))
    for path in result.files:
        print(f"wrote {path}")
    print(f"done in {time.perf_counter() - start:.1f} s")
    return 0
