"""``controller check`` and ``controller plan``: robot programs from the command line."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from controller.errors import ControllerError, ProgramError
from controller.language.actions import Motion
from controller.language.errorlog import count
from controller.language.files import SUFFIX, ProgramLibrary, check_text, read_text
from controller.language.interpreter import Interpreter, dry_run
from controller.robot import load_robot

DEFAULT_PROGRAMS = Path("programs")


def register(subparsers: argparse._SubParsersAction) -> None:
    check = subparsers.add_parser(
        "check", help="check robot programs; print errors as file:line:col: message")
    check.add_argument("programs", nargs="+", metavar="PROGRAM",
                       help="program files (NAME.prg), folders of them, or names of programs "
                            "in ./programs")
    check.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    check.set_defaults(func=_run_check)

    plan = subparsers.add_parser(
        "plan", help="plan a program's motions into a sampled joint trajectory, without running")
    plan.add_argument("program", metavar="PROGRAM", help="program file, or a name in ./programs")
    plan.add_argument("--out", required=True, help="trajectory text file to write")
    plan.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    plan.add_argument("--period", type=float, default=0.004,
                      help="interpolation period in seconds (default 0.004)")
    plan.add_argument("--input", action="append", default=[], metavar="N=ON|OFF",
                      help="state of digital input DI[N] for IF/WHILE (default: all OFF); "
                           "every WAIT for an input counts as satisfied")
    plan.set_defaults(func=_run_plan)


def resolve(name: str) -> Path:
    """A program argument: a path to a file, or the name of a program in ./programs."""
    path = Path(name)
    if path.suffix == SUFFIX or path.exists():
        return path
    return DEFAULT_PROGRAMS / f"{name}{SUFFIX}"


def _run_check(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    libraries: dict[Path, ProgramLibrary] = {}
    failed = 0
    paths = []
    for arg in args.programs:
        path = resolve(arg)
        paths.extend(sorted(path.glob(f"*{SUFFIX}")) if path.is_dir() else [path])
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
    return 1 if failed else 0


def _parse_inputs(specs: list[str]) -> tuple[bool, ...]:
    inputs = [False] * 16
    for spec in specs:
        index, _, value = spec.partition("=")
        if not index.isdigit() or not 1 <= int(index) <= 16 or value.upper() not in ("ON", "OFF"):
            raise SystemExit(f"controller plan: error: --input {spec!r}: write N=ON or N=OFF "
                             "with N from 1 to 16")
        inputs[int(index) - 1] = value.upper() == "ON"
    return tuple(inputs)


def _run_plan(args: argparse.Namespace) -> int:
    """Plan a program; every failure is one message (no traceback), a ControllerError's with
    its position (the CLI prints it), anything else as the bug it is."""
    try:
        return _plan(args)
    except (ControllerError, BrokenPipeError):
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

    robot = load_robot(args.robot)
    path = resolve(args.program)
    library = ProgramLibrary(path.parent, robot)
    program = library.load(path.stem)
    actions = dry_run(Interpreter(program, robot, library), _parse_inputs(args.input))
    requests = [a.request for a in actions if isinstance(a, Motion)]
    if not requests:
        print(f"{path}: no motion to plan")
        return 1
    trajectory = Planner(robot, period=args.period).plan(requests, robot.home)
    trajectory.write_txt(args.out)
    skipped = len(actions) - len(requests)
    plural = "" if len(requests) == 1 else "s"
    print(f"{path}: {len(requests)} motion{plural} planned, {trajectory.t[-1]:.3f} s, "
          f"{len(trajectory.t)} samples -> {args.out}"
          + (f" ({skipped} I/O and WAIT actions are not part of the trajectory)"
             if skipped else ""))
    return 0
