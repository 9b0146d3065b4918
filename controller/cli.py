"""The ``controller`` command: one sub-command per capability of the cabinet.

Each sub-package that offers commands has a CLI module (``robot_cli``, ``language_cli``, ...,
listed in :data:`COMMAND_MODULES`) with ``register(subparsers)``; it adds its sub-parsers and sets ``func`` on each, a callable taking
the parsed arguments and returning the exit code. Errors derived from
:class:`controller.errors.ControllerError` are printed (they say where and what to do) and
give exit code 1; bad command lines give 2, as argparse does. Every failure is one line on
stderr (``controller CMD: error: what; what to do``); Ctrl-C ends a command with exit code 130
(``serve`` handles it itself: "stopped", exit code 0).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from controller.cli_support import OneLineParser, UsageError
from controller.errors import ControllerError

COMMAND_MODULES = (
    "controller.robot.robot_cli",
    "controller.language.language_cli",
    "controller.experiment.experiment_cli",
    "controller.cell.bus_command",
    "controller.drives.standalone_command",
    "controller.runtime.service.cabinet_cli",
    "controller.runtime.service.identify_cli",
    "controller.batch.cli",
)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="controller",
        description="The virtual robot controller cabinet (SR4C arm, CANopen drives).",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:   # --help (0) or a usage error (2), already printed in one line
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    try:
        return int(args.func(args) or 0)
    except UsageError as exc:
        print(f"controller {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ControllerError as exc:
        print(f"controller {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        return 0
    except OSError as exc:   # a file or socket the command needed; say which and why
        where = f" {exc.filename}" if exc.filename else ""
        print(f"controller {args.command}: error:{where}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"controller {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
