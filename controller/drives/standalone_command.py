"""``controller drives``: the emulated drives alone on a CAN bus, for someone else's master.

Prints one line per NMT and CiA 402 state change until Ctrl-C (or ``--seconds``).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import threading
from pathlib import Path

from controller.canbridge.cli import add_arguments, check_arguments, serving
from controller.cli_support import UsageError

MAX_BITRATE = 8_000_000   # bit/s: CAN FD's data phase at most; classic CAN is 1 Mbit/s


def register(subparsers: argparse._SubParsersAction) -> None:
    cmd = subparsers.add_parser(
        "drives", help="run the emulated CiA 402 drives alone for your own CANopen master",
        description="Run the robot's emulated CiA 402 servo drives (one node per joint) on a CAN "
                    "bus and print each NMT and state change. Stop with Ctrl-C.")
    cmd.add_argument("--nodes", default="1-6", help="node ids, one per joint (default 1-6; e.g. 11-16)")
    cmd.add_argument("--interface", default="virtual",
                     help="python-can interface: virtual (this process only, unless --socketcand serves it), "
                          "socketcan, or serial (a serial port or pty as --channel; needs pyserial) (default virtual)")
    cmd.add_argument("--channel", default="drives", help="CAN channel, e.g. vcan0 (default: drives)")
    cmd.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    cmd.add_argument("--bus-log", metavar="FILE", help="log every frame (.log candump, .asc, .blf)")
    cmd.add_argument("--bitrate", type=int, default=1_000_000, help="bit/s (default 1000000)")
    cmd.add_argument("--parameter-dir", metavar="DIR",
                     help="folder of the parameters stored with 0x1010 (default: the user's state dir)")
    cmd.add_argument("--seconds", type=float, default=0.0,
                     help="stop after this many seconds (default 0: run until Ctrl-C)")
    add_arguments(cmd)                 # --socketcand PORT: masters in other processes, over loopback
    cmd.set_defaults(func=run)


def check_command_line(args: argparse.Namespace) -> None:
    """The numbers and the folder of the command line, before anything starts (a bad one is a
    usage error: exit code 2)."""
    if not math.isfinite(args.seconds) or args.seconds < 0:
        raise UsageError(f"--seconds {args.seconds:g}: must be 0 (until Ctrl-C) or a positive number of seconds")
    if not 0 < args.bitrate <= MAX_BITRATE:
        raise UsageError(f"--bitrate {args.bitrate}: give a bit rate in 1..{MAX_BITRATE}, e.g. 1000000")
    if args.parameter_dir:
        folder = Path(args.parameter_dir).expanduser()
        try:   # made if missing, as the drives would; a probe file shows it takes writes
            folder.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryFile(dir=folder):
                pass
        except OSError as exc:
            raise UsageError(f"--parameter-dir {args.parameter_dir}: cannot be written ({exc.strerror or exc}); "
                             "give a folder this user may write (it is made if missing)") from None


def run(args: argparse.Namespace, stop: threading.Event | None = None) -> int:
    """The command; ``stop`` (set from another thread) ends it early (for the Python API and tests)."""
    from controller.drives.standalone import StandaloneDrives, parse_nodes
    check_command_line(args)
    nodes = parse_nodes(args.nodes)
    check_arguments(args, args.channel)       # (before the drives start)
    stop = stop or threading.Event()

    def show(event):
        print(event, flush=True)

    options = {"bitrate": args.bitrate}
    if args.parameter_dir:
        options["parameter_dir"] = args.parameter_dir
    with StandaloneDrives(args.robot, nodes, args.interface, args.channel, bus_log=args.bus_log,
                          on_event=show, **options) as bench:
        print(f"{len(nodes)} emulated CiA 402 drives of {bench.robot.name} (nodes "
              f"{', '.join(map(str, nodes))}) on {args.interface} channel {args.channel!r}; "
              f"EDS: {bench.eds}; Ctrl-C stops", flush=True)
        with serving(args, args.interface, args.channel):
            try:
                stop.wait(args.seconds if args.seconds > 0 else None)
            except KeyboardInterrupt:
                print("stopped", file=sys.stderr)
    return 0
