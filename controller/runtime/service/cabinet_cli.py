"""``controller run`` and ``controller serve``: the cabinet from the command line."""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import time
from pathlib import Path

from controller.cli_support import PERIOD_HELP, UsageError, finite_float, parse_inputs, parse_period
from controller.errors import ControllerError
from controller.language.language_cli import resolve, trajectory_output
from controller.outputs import check_writable
from controller.runtime.kernel.peripherals import default_cell_file, load_cell_file

#: Largest --timeout [s] (controller seconds in lockstep).
MAX_TIMEOUT = 7 * 24 * 3600.0


def cell_file_argument(cell: str | None, no_cell: bool, programs: Path) -> Path | None:
    """``--cell FILE`` / ``--no-cell``: the cell file to load (validated now), or None.

    Default: ``programs/cell.yaml`` beside the programs when it exists."""
    if no_cell:
        if cell is not None:
            raise UsageError("--cell and --no-cell contradict each other; give one")
        return None
    path = Path(cell) if cell is not None else default_cell_file(programs)
    if path is not None:
        load_cell_file(path)          # every error as file:line: ... before anything starts
    return path


def add_cell_options(parser: argparse.ArgumentParser) -> None:
    """``--cell FILE``, ``--no-cell`` and ``--plant`` (for run and serve; the pendant has its own)."""
    parser.add_argument("--plant", choices=("dynamics", "inertia"), default=None,
                        help="the emulated drives' plant: dynamics (the arm's weight, friction, holding "
                             "brakes, hard stops; collision supervision on; the default, or the cell "
                             "file's 'plant:') or inertia (each axis a lone inertia, about twice as cheap)")
    parser.add_argument("--cell", metavar="FILE",
                        help="cell file: how the simulated cell answers the outputs (default: "
                             "cell.yaml beside the programs, when present)")
    parser.add_argument("--no-cell", action="store_true", help="no simulated peripherals")


def register(subparsers: argparse._SubParsersAction) -> None:
    run = subparsers.add_parser(
        "run", help="run a program end to end through six emulated CANopen drives and print a summary")
    run.add_argument("program", metavar="PROGRAM", help="program file, or a name in ./programs")
    run.add_argument("--realtime", action="store_true",
                     help="pace the cycles by the wall clock (default: lockstep, as fast as the drives answer)")
    run.add_argument("--out", metavar="FILE", help="write the planned trajectory (mm, deg; .txt or .csv)")
    run.add_argument("--bus-log", metavar="FILE", help="log every CAN frame (.asc, .log or .blf)")
    run.add_argument("--alarm-log", metavar="FILE", help="append the alarms to this file")
    run.add_argument("--override", type=finite_float, default=100.0, help="speed override in %% (1-100, default 100)")
    run.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    run.add_argument("--period", default="4ms", help=PERIOD_HELP)
    run.add_argument("--timeout", type=finite_float, default=3600.0,
                     help="give up after this many seconds: controller time in lockstep, wall time "
                          "with --realtime (default 3600)")
    run.add_argument("--input", action="append", default=[], metavar="N=ON|OFF",
                     help="set digital input DI[N] before the run (not one the cell file drives)")
    add_cell_options(run)
    run.set_defaults(func=_run)

    serve = subparsers.add_parser(
        "serve", help="run the cabinet (drives, bus, runtime) and serve its API on a loopback socket")
    serve.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    serve.add_argument("--port", type=int, default=5020, help="TCP port (default 5020; 0 picks a free one)")
    serve.add_argument("--programs", default="programs", help="folder of *.prg programs (default ./programs)")
    serve.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    serve.add_argument("--period", default="4ms", help=PERIOD_HELP)
    serve.add_argument("--alarm-log", metavar="FILE", help="append the alarms to this file")
    serve.add_argument("--bus-log", metavar="FILE", help="log every CAN frame (.asc, .log or .blf)")
    serve.add_argument("--interface", default="virtual",
                       help="python-can interface of the cell's bus (default virtual: six emulated drives; "
                            "socketcan: real drives on --channel, e.g. can0)")
    serve.add_argument("--channel", default=None, help="the bus channel (default: one of its own on virtual)")
    serve.add_argument("--token", help="the token clients must send first (needed off loopback)")
    serve.add_argument("--token-file", metavar="FILE",
                       help="read the token from FILE, or create it there (owner-only) when missing")
    add_cell_options(serve)
    serve.set_defaults(func=_serve)


def _cabinet(**kwargs):
    """A VirtualController whose child processes (the realtime planner) ignore SIGINT: Ctrl-C
    reaches the whole process group, and only this process should answer it. A child inherits
    "ignored" (Python then installs no KeyboardInterrupt handler in it); this process gets its
    previous handler back."""
    from controller.runtime import VirtualController

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        return VirtualController(**kwargs)
    finally:
        signal.signal(signal.SIGINT, previous)


def _logs(args: argparse.Namespace) -> None:
    if args.alarm_log:
        check_writable(args.alarm_log, "--alarm-log")
    if args.bus_log:
        if Path(args.bus_log).suffix.lower() not in (".asc", ".log", ".blf"):
            raise ControllerError(f"--bus-log {args.bus_log}: the bus log must end in .asc, .log or .blf")
        check_writable(args.bus_log, "--bus-log")


PLANT_TEXT = {"dynamics": "dynamics (the arm's weight, friction, holding brakes, hard stops; collision supervision on)",
              "inertia": "inertia (each axis a lone inertia: no gravity, no collision supervision)"}


def _still(snap: dict) -> bool:
    return snap.get("servo") and all(abs(v) < 0.01 for v in snap["joint_velocities"])   # deg/s


def holding_torque(cabinet, settle: float = 0.5) -> str | None:
    """The joint torques the drives report once the arm stands (0x6077 through the gears,
    waiting up to ``settle`` seconds for it), or None when it does not stand servo on."""
    cabinet.run_until(lambda: _still(cabinet.snapshot()), settle)
    snap = cabinet.snapshot()
    if not _still(snap):
        return None
    joints = cabinet.robot.joints
    return " ".join(f"{j.name} {d['torque'] / 100.0 * j.drive.rated_torque * j.gear_ratio:.2f}"
                    for j, d in zip(joints, snap["drives"]))


def _run(args: argparse.Namespace) -> int:
    from controller.runtime.service.run_to_end import run_to_end

    period = parse_period(args.period)
    if not 1.0 <= args.override <= 100.0:
        raise UsageError(f"--override {args.override:g}: use 1 to 100 (%)")
    if not 0.0 < args.timeout <= MAX_TIMEOUT:
        raise UsageError(f"--timeout {args.timeout:g}: give 0 < seconds <= {MAX_TIMEOUT:g}")
    inputs = parse_inputs(args.input)
    path = resolve(args.program)
    cell = cell_file_argument(args.cell, args.no_cell, path.parent)
    driven_inputs: tuple[int, ...] = ()
    if cell is not None:
        driven_inputs = load_cell_file(cell).driven_inputs
        driven = set(driven_inputs) & set(inputs)
        if driven:
            n = min(driven)
            raise UsageError(f"--input {n}: DI[{n}] is driven by the cell file {cell}; drop the "
                             "--input or give --no-cell")
    out = trajectory_output(args.out) if args.out else None
    _logs(args)
    clock = "realtime" if args.realtime else "lockstep"
    with _cabinet(robot=args.robot, programs_dir=path.parent, clock=clock, period=period,
                  alarm_log=args.alarm_log, bus_log=args.bus_log, cell_file=cell, plant=args.plant) as cabinet:
        summary, plan = run_to_end(cabinet, path.stem, override=args.override, timeout=args.timeout,
                                   inputs=inputs)
        rest = holding_torque(cabinet)
    print(f"plant            {PLANT_TEXT[cabinet.plant]}")
    if rest is not None:
        print(f"holding torque   at the end, as the drives report it (N m at the joints): {rest}")
    if cell is not None:
        print(f"cell file        {cell} (drives {', '.join(f'DI[{i}]' for i in driven_inputs)})")
    for line in summary.lines():
        print(line)
    if out is not None and plan is not None:
        (plan.write_csv if out.suffix == ".csv" else plan.write_txt)(out)
        print(f"trajectory       {len(plan)} planned samples written to {out}")
    faults = [a for a in summary.alarms if a["severity"] == "fault"]
    if summary.result != "done" or faults:
        why = f": {summary.message}" if summary.result == "timeout" and summary.message else ""
        print(f"controller run: {path}: the program did not end cleanly ({summary.result}){why}",
              file=sys.stderr)
        return 1
    return 0


def _serve_token(args: argparse.Namespace) -> str | None:
    """The token to require, checked before anything starts; off loopback there must be one."""
    from controller.runtime.service.server import is_loopback
    from controller.runtime.wire.tokens import load_or_create_token, others_may_read

    if args.token and args.token_file:
        raise UsageError("--token and --token-file: give one of them")
    token = args.token
    if args.token_file:
        token, created = load_or_create_token(args.token_file)
        if created:
            print(f"controller serve: created the token file {args.token_file} (owner-only)", flush=True)
        elif others_may_read(args.token_file):
            mode = os.stat(args.token_file).st_mode & 0o777
            print(f"controller serve: warning: the token file {args.token_file} is readable by others "
                  f"(mode {mode:04o}): anyone who reads it can move the robot; chmod 600 {args.token_file}",
                  file=sys.stderr, flush=True)
    if token is not None and (not token or len(token) > 256 or any(c.isspace() for c in token)):
        raise UsageError("--token: give 1 to 256 characters without spaces")
    if not is_loopback(args.host):
        if token is None:
            raise ControllerError(f"--host {args.host} is not loopback: anyone who reaches it could move "
                                  "the robot; give --token-file FILE (or --token) or serve on 127.0.0.1")
        print(f"controller serve: warning: serving on {args.host}: this API moves a robot; only clients "
              "with the token can connect", file=sys.stderr, flush=True)
    return token


def process_age() -> float:
    """Seconds since this process started (Linux: /proc; elsewhere since the first call)."""
    try:
        start_ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return max(0.0, uptime - start_ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return time.monotonic() - _FIRST_CALL


_FIRST_CALL = time.monotonic()


def _serve(args: argparse.Namespace) -> int:
    from controller.runtime.service.server import ControllerServer
    from controller.runtime.service.urgency import SWITCH_INTERVAL

    imported = process_age()
    period = parse_period(args.period)
    if not 0 <= args.port <= 65535:
        raise UsageError(f"--port {args.port}: give a TCP port from 1 to 65535 (0 picks a free one)")
    programs = Path(args.programs)
    if programs.exists() and not programs.is_dir():
        raise ControllerError(f"--programs {programs}: is a file; give the folder of your .prg programs")
    token = _serve_token(args)
    cell = cell_file_argument(args.cell, args.no_cell, programs)
    _logs(args)
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        with _cabinet(robot=args.robot, programs_dir=programs, clock="realtime", period=period,
                      alarm_log=args.alarm_log, bus_log=args.bus_log, cell_file=cell,
                      interface=args.interface, channel=args.channel, plant=args.plant) as cabinet:
            try:
                server = ControllerServer(cabinet, args.host, args.port, token=token)
            except OSError as exc:
                why = os.strerror(exc.errno) if exc.errno else str(exc)
                raise ControllerError(f"cannot listen on {args.host}:{args.port} "
                                      f"({why.lower()}); stop what uses that port or give another "
                                      "--port (0 picks a free one)") from None
            with server:
                sys.setswitchinterval(SWITCH_INTERVAL)   # (the E-stop's path, see urgency)
                where = f"; cell file {cell}" if cell is not None else ""
                print(f"controller serve: listening on {server.host}:{server.port} "
                      f"(programs in {programs.resolve()}{where}); Ctrl-C stops", flush=True)
                cabinet.wait_ready()       # the planner's process, loading while sessions come
                print(f"controller serve: started in {process_age():.2f} s: python and imports {imported:.2f} s, "
                      + ", ".join(f"{k} {v:.2f} s" for k, v in cabinet.boot_seconds.items()), flush=True)
                while not stop.wait(0.5):
                    if cabinet.loop_error is not None:
                        print(f"controller serve: error: {cabinet.loop_error}", file=sys.stderr)
                        return 1
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    print("controller serve: stopped", flush=True)
    return 0
