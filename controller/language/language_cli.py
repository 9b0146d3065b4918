"""``controller check`` and ``controller plan``: robot programs from the command line."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from controller.cli_support import (DEFAULT_PROGRAMS, PERIOD_HELP, UsageError, inputs_tuple,
                                    parse_inputs, parse_period, resolve_check_argument,
                                    resolve_program)
from controller.errors import ControllerError, ProgramError
from controller.outputs import check_writable
from controller.language.actions import Motion
from controller.language.errorlog import count
from controller.language.files import SUFFIX, ProgramLibrary, check_text, read_text
from controller.language.interpreter import Interpreter, dry_run
from controller.robot import load_robot


def register(subparsers: argparse._SubParsersAction) -> None:
    check = subparsers.add_parser(
        "check", help="check robot programs; print errors as file:line:col: message")
    check.add_argument("programs", nargs="+", metavar="PROGRAM",
                       help="program files (NAME.prg), names of programs in ./programs, or "
                            "folders of programs (a name is a program first)")
    check.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    check.set_defaults(func=_run_check)

    plan = subparsers.add_parser(
        "plan", help="plan a program's motions into a sampled joint trajectory, without running")
    plan.add_argument("program", metavar="PROGRAM", help="program file, or a name in ./programs")
    plan.add_argument("--out", required=True, metavar="FILE",
                      help="trajectory file to write: .txt (the paper's Step 5 format) or .csv")
    plan.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    plan.add_argument("--period", default="4ms", help=PERIOD_HELP)
    plan.add_argument("--input", action="append", default=[], metavar="N=ON|OFF",
                      help="state of digital input DI[N] for IF/WHILE (default: all OFF); "
                           "every WAIT for an input counts as satisfied")
    plan.set_defaults(func=_run_plan)


def resolve(name: str) -> Path:
    """A program argument: a path to a file, or the name of a program in ./programs."""
    return resolve_program(name, DEFAULT_PROGRAMS)


def trajectory_output(text: str, option: str = "--out") -> Path:
    """A trajectory file to write (.txt or .csv), checked writable before any work."""
    out = Path(text)
    if out.suffix not in (".txt", ".csv"):
        raise ControllerError(f"{option} {out}: the trajectory file must end in .txt or .csv")
    return check_writable(out, option)


def _run_check(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    libraries: dict[Path, ProgramLibrary] = {}
    failed = 0
    paths = []
    for arg in args.programs:
        path, folder = resolve_check_argument(arg, DEFAULT_PROGRAMS)
        if folder:
            found = sorted(p for p in path.glob(f"*{SUFFIX}") if p.is_file())
            if not found:
                raise ControllerError(f"{path}: no {SUFFIX} programs in this folder; give "
                                      "program files, names in ./programs or a folder of programs")
            paths.extend(found)
        else:
            paths.append(path)
    for path in paths:
        library = libraries.setdefault(path.parent, ProgramLibrary(path.parent, robot))
        try:
            _, errors = check_text(read_text(path), str(path), robot, library)
        except ProgramError as exc:
            errors = [exc]
        for err in errors:
            print(err.render(), file=sys.stderr)
        if errors:
            failed += 1
            total = count(errors)
            print(f"{path}: {total} error{'s' if total > 1 else ''}", file=sys.stderr)
        else:
            print(f"{path}: ok")
    plural = "" if len(paths) == 1 else "s"
    print(f"{len(paths)} program{plural} checked, {failed} with errors")
    return 1 if failed else 0


def _run_plan(args: argparse.Namespace) -> int:
    """Plan a program; every failure is one message (no traceback), a ControllerError's with
    its position (the CLI prints it), anything else as the bug it is."""
    try:
        return _plan(args)
    except (ControllerError, UsageError, BrokenPipeError):
        raise
    except OSError as exc:        # the --out file cannot be written, a folder cannot be read
        print(f"controller plan: error: {exc}", file=sys.stderr)
        return 1
    except Exception as exc:      # a bug: still one message a person can report
        print(f"controller plan: internal error while planning {args.program}: "
              f"{type(exc).__name__}: {exc} (this is a bug: please report it with the program)",
              file=sys.stderr)
        return 3


def _plan(args: argparse.Namespace) -> int:
    from controller.planner import Planner

    period = parse_period(args.period)
    inputs = inputs_tuple(parse_inputs(args.input))
    path = resolve(args.program)
    out = trajectory_output(args.out)
    robot = load_robot(args.robot)
    library = ProgramLibrary(path.parent, robot)
    program = library.load(path.stem)
    actions = dry_run(Interpreter(program, robot, library), inputs)
    motions = [a for a in actions if isinstance(a, Motion)]
    # each move with its LOAD: the planner slows what would need more than the peak torque
    requests = [replace(a.request, payload=a.payload) if a.payload is not None else a.request
                for a in motions]
    if not requests:
        print(f"{path}: no motion to plan")
        return 1
    planner = Planner(robot, period=period)
    trajectory = planner.plan(requests, robot.home)
    (trajectory.write_csv if out.suffix == ".csv" else trajectory.write_txt)(out)
    skipped = len(actions) - len(requests)
    plural = "" if len(requests) == 1 else "s"
    print(f"{path}: {len(requests)} motion{plural} planned, {trajectory.t[-1]:.3f} s, "
          f"{len(trajectory.t)} samples -> {out}"
          + (f" ({skipped} I/O and WAIT actions are not part of the trajectory)"
             if skipped else ""))
    from controller.planner.torque import torque_peaks

    peaks = torque_peaks(robot, trajectory, [a.payload for a in motions], planner.checks.torque)
    print("torque peaks (% of each joint's peak torque, with the program's LOAD): "
          + ", ".join(f"{name} {100 * v:.0f} %" for name, v in zip(robot.joint_names, peaks.overall)))
    for slowed in trajectory.slowed:
        source = trajectory.sources[slowed.move]
        print((f"{source}: " if source is not None else "")
              + slowed.describe(trajectory.labels, robot.joint_names))
    return 0
