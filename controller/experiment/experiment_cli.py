"""``controller experiment``: the seed paper's experiment from the command line."""

from __future__ import annotations

import argparse
import sys
import time

from controller.cli_support import PERIOD_HELP, finite_float, parse_period
from controller.outputs import check_writable
from controller.robot import load_robot

MM = 1e-3   # the CLI's mm become SI here, once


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
    lem.add_argument("--period", default="4ms", help=PERIOD_HELP)
    lem.add_argument("--speed", type=finite_float, default=100.0, metavar="MM_S",
                     help="programmed TCP speed in mm/s (default 100)")
    lem.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    lem.set_defaults(func=_run_lemniscate)


def _run_lemniscate(args: argparse.Namespace) -> int:
    from controller.experiment.lemniscate import metrics_markdown, run_lemniscate

    period = parse_period(args.period)
    if not args.speed > 0:
        print(f"controller experiment lemniscate: error: --speed must be > 0 mm/s, "
              f"got {args.speed:g}", file=sys.stderr)
        return 2
    robot = load_robot(args.robot)
    check_writable(args.out, "--out", folder=True)
    start = time.perf_counter()
    result = run_lemniscate(args.out, period=period, speed=args.speed * MM,
                            robot=robot, figures=not args.no_figures)
    print(metrics_markdown(result.metrics, period, args.speed * MM))
    for path in result.files:
        print(f"wrote {path}")
    print(f"done in {time.perf_counter() - start:.1f} s")
    return 0
