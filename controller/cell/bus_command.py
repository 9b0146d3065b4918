"""``controller bus load | demo | dump``: the virtual CAN from the command line.

The CLI edge of the master and the drives together (the demo runs both, so it lives where
they are composed): periods in ms, speeds in deg/s, following errors in degrees, loads in
percent; converted to SI here. ``controller drives`` is :mod:`controller.drives.standalone_command`.
"""

from __future__ import annotations

import argparse
import math
import warnings

import can
import numpy as np

from controller.cli_support import PERIOD_HELP, finite_float, parse_period
from controller.errors import BusConfigError
from controller.outputs import check_writable


def register(subparsers: argparse._SubParsersAction) -> None:
    bus = subparsers.add_parser("bus", help="the virtual CAN: bus load, a lockstep demo run, log dump")
    sub = bus.add_subparsers(dest="bus_command", metavar="ACTION", required=True)

    load = sub.add_parser("load", help="predicted bus load of six axes per interpolation period")
    load.add_argument("periods", nargs="*", default=["1", "2", "4", "8", "16"], metavar="PERIOD",
                      help="periods: 4ms or 0.004s, a plain number is ms (default: 1 2 4 8 16)")
    load.add_argument("--bitrate", type=int, default=1_000_000, help="bit/s (default 1000000)")
    load.set_defaults(func=_run_load)

    demo = sub.add_parser("demo", help="boot, configure and enable six emulated drives, stream a "
                                       "motion in lockstep, report following errors and the bus")
    demo.add_argument("--cycles", type=int, default=1000, help="interpolation periods (default 1000)")
    demo.add_argument("--period", default="4ms", help=PERIOD_HELP)
    demo.add_argument("--speed", type=finite_float, default=30.0, metavar="DEG_S",
                      help="peak joint speed of the swing in deg/s (default 30)")
    demo.add_argument("--log", help="write the bus log here (.log candump, .asc, .blf)")
    demo.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    demo.set_defaults(func=_run_demo)

    dump = sub.add_parser("dump", help="print a bus log (.log, .asc, .blf) with each frame's CANopen meaning")
    dump.add_argument("path", help="the log file")
    dump.add_argument("--limit", type=int, default=0, help="print at most this many frames (0: all)")
    dump.set_defaults(func=_run_dump)


def _run_load(args: argparse.Namespace) -> int:
    from controller.fieldbus.busload import predict_load
    from controller.bus.config import RPDO_BYTES, TPDO_BYTES
    print(f"six axes, RPDO {RPDO_BYTES} + TPDO {TPDO_BYTES} bytes, SYNC, heartbeats at 50 ms, "
          f"{args.bitrate / 1e6:g} Mbit/s")
    print(" period   frames/cycle   load nominal   worst case   fits")
    if args.bitrate <= 0:
        raise BusConfigError(f"--bitrate {args.bitrate}: give a positive bit rate, e.g. 1000000")
    for text in args.periods:
        ms = parse_period(text, check_range=False) * 1e3
        est = predict_load(6, ms * 1e-3, args.bitrate, RPDO_BYTES, TPDO_BYTES, 0.05)
        print(f"{ms:5g} ms   {est.frames_per_cycle:12.1f}   {100 * est.nominal:11.1f} %   "
              f"{100 * est.worst:8.1f} %   {'yes' if est.fits else 'NO'}")
    return 0


def _run_demo(args: argparse.Namespace) -> int:
    from controller.bus import CanopenMaster
    from controller.drives import emulate_drives
    from controller.robot import load_robot
    if args.cycles < 1:
        raise BusConfigError(f"--cycles {args.cycles}: must be at least 1")
    period = parse_period(args.period)
    if args.log:
        check_writable(args.log, "--log")
    robot = load_robot(args.robot)
    channel = f"cli-demo-{id(args)}"
    swing = math.radians(args.speed) * 1.2 / math.pi     # amplitude of a 1.2 s cosine swing
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with emulate_drives(robot, channel=channel) as drives:
            with CanopenMaster(robot, simulation=drives.simulation, channel=channel, period=period, log=args.log) as master:
                fb = master.start()
                q0 = fb.position.copy()
                worst = np.zeros(6)
                for k in range(1, args.cycles + 1):
                    t = k * period
                    fb = master.cycle(q0 + swing * 0.5 * (1 - np.cos(2 * math.pi * t / 1.2)))
                    worst = np.maximum(worst, np.abs(fb.following_error))
                stats = master.statistics()
                alarms = master.active_alarms
                master.disable()
    for w in caught:
        print(f"warning: {w.message}")
    print(f"{args.cycles} cycles of {period * 1e3:g} ms in lockstep ({args.cycles * period:g} s simulated)")
    print("joint   state                 max following error (deg)")
    for name, state, err in zip(robot.joint_names, fb.state, np.degrees(worst)):
        print(f"{name:5}   {state:20}  {err:10.4f}")
    print(f"bus: {100 * stats.load:.1f} % load per cycle ({100 * stats.load_worst:.1f} % worst case), "
          f"{stats.frames_tx} frames sent, {stats.frames_rx} received, {stats.missing_tpdos} TPDOs missing")
    for alarm in alarms:
        print(f"alarm: {alarm}")
    if args.log:
        print(f"bus log: {args.log}")
    return 1 if alarms else 0


def _run_dump(args: argparse.Namespace) -> int:
    from controller.bus.frames import describe_frame
    try:
        reader = can.LogReader(args.path)
    except (OSError, ValueError) as exc:
        raise BusConfigError(f"{args.path}: cannot read bus log: {exc}; give a .log, .asc or .blf file") from exc
    count = 0
    for msg in reader:
        direction = "R" if msg.is_rx else "T"
        print(f"{msg.timestamp:12.6f}  {direction}  {msg.arbitration_id:03X}  "
              f"{bytes(msg.data).hex().upper():16}  {describe_frame(msg.arbitration_id, msg.data)}")
        count += 1
        if args.limit and count >= args.limit:
            break
    return 0
