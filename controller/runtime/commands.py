"""``controller run`` and ``controller serve``: the cabinet from the command line."""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path

from controller.errors import ControllerError
from controller.language.commands import resolve


def register(subparsers: argparse._SubParsersAction) -> None:
    run = subparsers.add_parser(
        "run", help="run a program end to end through six emulated CANopen drives and print a summary")
    run.add_argument("program", metavar="PROGRAM", help="program file, or a name in ./programs")
    run.add_argument("--realtime", action="store_true",
                     help="pace the cycles by the wall clock (default: lockstep, as fast as the drives answer)")
    run.add_argument("--out", metavar="FILE", help="write the planned trajectory (mm, deg; .txt or .csv)")
    run.add_argument("--bus-log", metavar="FILE", help="log every CAN frame (.asc, .log or .blf)")
    run.add_argument("--alarm-log", metavar="FILE", help="append the alarms to this file")
    run.add_argument("--override", type=float, default=100.0, help="speed override in %% (1-100, default 100)")
    run.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    run.add_argument("--period", type=float, default=0.004, help="interpolation period in s (default 0.004)")
    run.add_argument("--timeout", type=float, default=3600.0, help="give up after this many seconds (default 3600)")
    run.set_defaults(func=_run)

    serve = subparsers.add_parser(
        "serve", help="run the cabinet (drives, bus, runtime) and serve its API on a loopback socket")
    serve.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    serve.add_argument("--port", type=int, default=5020, help="TCP port (default 5020; 0 picks a free one)")
    serve.add_argument("--programs", default="programs", help="folder of *.prg programs (default ./programs)")
    serve.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    serve.add_argument("--period", type=float, default=0.004, help="interpolation period in s (default 0.004)")
    serve.add_argument("--alarm-log", metavar="FILE", help="append the alarms to this file")
    serve.add_argument("--bus-log", metavar="FILE", help="log every CAN frame (.asc, .log or .blf)")
    serve.set_defaults(func=_serve)


def _check_period(period: float) -> None:
    if not 0.001 <= period <= 0.016:
        raise ControllerError(f"--period {period}: the interpolation period must be 0.001 to 0.016 s")


def _run(args: argparse.Namespace) -> int:
    from controller.runtime.batch import run_to_end
    from controller.runtime import VirtualController

    _check_period(args.period)
    if not 1.0 <= args.override <= 100.0:
        raise ControllerError(f"--override {args.override}: use 1 to 100 (%)")
    path = resolve(args.program)
    if not path.exists():
        raise ControllerError(f"{path}: no such program file (give a .prg file or a name in ./programs)")
    out = Path(args.out) if args.out else None
    if out is not None and out.suffix not in (".txt", ".csv"):
        raise ControllerError(f"--out {out}: the trajectory file must end in .txt or .csv")
    clock = "realtime" if args.realtime else "lockstep"
    with VirtualController(args.robot, programs_dir=path.parent, clock=clock, period=args.period,
                           alarm_log=args.alarm_log, bus_log=args.bus_log) as cabinet:
        summary, plan = run_to_end(cabinet, path.stem, override=args.override, timeout=args.timeout)
    for line in summary.lines():
        print(line)
    if out is not None and plan is not None:
        (plan.write_csv if out.suffix == ".csv" else plan.write_txt)(out)
        print(f"trajectory       {len(plan)} planned samples written to {out}")
    faults = [a for a in summary.alarms if a["severity"] == "fault"]
    if summary.result != "done" or faults:
        print(f"controller run: {path}: the program did not end cleanly ({summary.result})", file=sys.stderr)
        return 1
    return 0


def _serve(args: argparse.Namespace) -> int:
    from controller.runtime import VirtualController
    from controller.runtime.server import ControllerServer

    _check_period(args.period)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    with VirtualController(args.robot, programs_dir=args.programs, clock="realtime", period=args.period,
                           alarm_log=args.alarm_log, bus_log=args.bus_log) as cabinet:
        with ControllerServer(cabinet, args.host, args.port) as server:
            print(f"controller serve: listening on {server.host}:{server.port} "
                  f"(programs in {Path(args.programs).resolve()}); Ctrl-C stops", flush=True)
            while not stop.wait(0.5):
                if cabinet.loop_error is not None:
                    print(f"controller serve: {cabinet.last_error}", file=sys.stderr)
                    return 1
    print("controller serve: stopped", flush=True)
    return 0
