"""The ``pendant`` command.

``pendant``                    start a cabinet process (``controller serve``) and attach to it
``pendant --connect HOST:PORT``  attach to a running ``controller serve``
``pendant --web``              serve the pendant to a browser on localhost (textual-serve)
``pendant --in-process``       run the controller in this process (debugging)
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from pendant.processes import Cabinet, PendantStartError, PendantUsageError, attach, in_process, parse_address, start_cabinet


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pendant", description="The SR4C teach pendant (Textual).")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--connect", metavar="HOST:PORT", help="attach to a running `controller serve`")
    parser.add_argument("--token-file", metavar="FILE", help="with --connect: the token file of a controller served off loopback")
    where.add_argument("--in-process", action="store_true", help="run the controller inside the pendant's process")
    parser.add_argument("--robot", default="sr4c", help="robot name or file for a controller the pendant starts (default sr4c)")
    parser.add_argument("--programs", default="programs", help="programs folder for a controller the pendant starts (default ./programs)")
    parser.add_argument("--cell", metavar="FILE", help="cell file (simulated peripherals) for a controller the pendant starts (default: cell.yaml beside the programs, when present)")
    parser.add_argument("--no-cell", action="store_true", help="no simulated peripherals in a controller the pendant starts")
    parser.add_argument("--plant", choices=("dynamics", "inertia"), default=None, help="the emulated drives' plant of a controller the pendant starts: dynamics (the arm's weight, brakes, collision supervision; the default) or inertia")
    parser.add_argument("--open", metavar="PROGRAM", dest="program", help="open this program in the editor at start")
    parser.add_argument("--web", action="store_true", help="serve the pendant to a browser (textual-serve) instead of this terminal")
    parser.add_argument("--web-host", default="localhost", help="address for --web (default localhost)")
    parser.add_argument("--web-port", type=int, default=8000, help="port for --web (default 8000)")
    return parser


def _serve_web(args: argparse.Namespace) -> int:
    from textual_serve.server import Server

    cabinet = None
    if args.in_process:  # each browser gets a pendant with a controller of its own
        command = [sys.executable, "-m", "pendant", "--in-process", "--programs", args.programs, "--robot", args.robot, *_cell_options(args)]
        target = "in each pendant's process"
    else:  # one cabinet, every browser's pendant attaches to it (the first takes control)
        target = args.connect
        if target is None:
            cabinet = Cabinet(robot=args.robot, programs=args.programs, cell=_cell_options(args))
            cabinet.wait_ready()
            target = f"{cabinet.host}:{cabinet.port}"
        command = [sys.executable, "-m", "pendant", "--connect", target]
    if args.program:
        command += ["--open", args.program]
    try:
        print(f"pendant: serving on http://{args.web_host}:{args.web_port} (controller at {target}); Ctrl+C stops", file=sys.stderr)
        Server(shlex.join(command), host=args.web_host, port=args.web_port, title="SR4C teach pendant").serve()
    finally:
        if cabinet is not None:
            cabinet.shutdown()
    return 0


def check_programs_folder(folder: str) -> Path:
    """The programs folder of a controller the pendant starts: it must exist (a typo would
    otherwise start an empty pendant that creates the folder on the first save)."""
    path = Path(folder).expanduser().resolve()
    if not path.is_dir():
        what = "is not a folder" if path.exists() else "does not exist"
        raise PendantStartError(f"programs folder {path} {what}: create it (mkdir -p {shlex.quote(str(path))}) or pass --programs FOLDER")
    return path


def _cell_options(args: argparse.Namespace) -> list[str]:
    """The cell options (and ``--plant``) to hand to the controller the pendant starts."""
    plant = ["--plant", args.plant] if args.plant else []
    if args.no_cell:
        return ["--no-cell", *plant]
    return (["--cell", str(Path(args.cell).resolve())] if args.cell else []) + plant


def _in_process_cell(args: argparse.Namespace) -> str | None:
    """The cell file of an in-process controller (validated), as ``controller serve`` picks it."""
    from controller.cli_support import UsageError
    from controller.runtime.service.cabinet_cli import cell_file_argument
    from controller.errors import ControllerError

    try:
        path = cell_file_argument(args.cell, args.no_cell, Path(args.programs))
    except (UsageError, ControllerError) as exc:
        raise PendantStartError(str(exc)) from None
    return str(path) if path is not None else None


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return _main(args)
    except KeyboardInterrupt:   # Ctrl-C in the terminal (while starting, or with --web)
        print("pendant: stopped", file=sys.stderr)
        return 0


def _main(args: argparse.Namespace) -> int:
    if args.cell and args.connect:
        print("pendant: error: --cell is for a controller the pendant starts; give it to "
              "`controller serve --cell FILE` instead", file=sys.stderr)
        return 2
    programs_folder: Path | None = None
    try:
        if not args.connect:
            programs_folder = check_programs_folder(args.programs)
        if args.web:
            return _serve_web(args)
        if args.connect:
            token = None
            if args.token_file:
                from controller.runtime.wire.tokens import read_token
                token = read_token(args.token_file)
            connection = attach(*parse_address(args.connect), token=token)
        elif args.in_process:
            connection = in_process(args.robot, args.programs, _in_process_cell(args), plant=args.plant)
        else:
            _, connection = start_cabinet(args.robot, args.programs, _cell_options(args))
    except PendantStartError as exc:
        print(f"pendant: error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, PendantUsageError) else 1
    from pendant.app import PendantApp

    try:
        PendantApp(connection, initial_program=args.program, programs_folder=str(programs_folder) if programs_folder else None).run()
    finally:
        connection.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
