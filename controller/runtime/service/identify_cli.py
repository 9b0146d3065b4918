"""``controller identify-load``: load identification on an emulated cell, from the command line.

The cabinet runs in lockstep on the dynamics plant, carrying ``--payload`` on its flange (what
the emulated arm really holds; the controller is not told); an operator's session takes control,
switches the servo on in T2 and holds the enabling switch while ``identify_load`` moves the arm;
``load_identification`` prints the fit with each value's uncertainty and the LOAD line to put
into the program (or to give ``set_load``).
"""

from __future__ import annotations

import argparse
import tempfile

from controller.cli_support import PERIOD_HELP, UsageError, finite_float, parse_period
from controller.errors import ControllerError

#: [s] how often the CLI's operator refreshes the enabling switch (its watchdog is longer).
ENABLING_REFRESH = 0.1


def _payload(text: str | None):
    from controller.robot.dynamics import Payload

    if text is None:
        return None
    try:
        mass, *cog = (float(v) for v in text.split(","))
    except ValueError:
        raise UsageError(f"--payload {text}: give KG,X,Y,Z (kg, centre of gravity in mm on the flange)") from None
    if len(cog) != 3:
        raise UsageError(f"--payload {text}: give four numbers KG,X,Y,Z")
    try:
        return Payload.of(mass, [c * 1e-3 for c in cog])
    except ValueError as exc:
        raise UsageError(f"--payload {text}: {exc}") from None


def register(subparsers: argparse._SubParsersAction) -> None:
    cmd = subparsers.add_parser("identify-load", help="find the payload's mass and centre of gravity from "
                                "the drives' torques (emulated cell, lockstep)")
    cmd.add_argument("--payload", metavar="KG,X,Y,Z", help="what the emulated arm carries on its flange "
                     "(kg, mm); the controller is not told (default: nothing)")
    cmd.add_argument("--duration", type=finite_float, default=6.0, help="the excitation [s] (2-60, default 6)")
    cmd.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    cmd.add_argument("--period", default="4ms", help=PERIOD_HELP)
    cmd.set_defaults(func=_identify)


def _ok(session, name: str, **args) -> dict:
    reply = session.command(name, **args)
    if not reply.ok:
        raise ControllerError(str(reply.error))
    return reply.data


def _identify(args: argparse.Namespace) -> int:
    from controller.runtime import VirtualController

    period = parse_period(args.period)
    if not 2.0 <= args.duration <= 60.0:
        raise UsageError(f"--duration {args.duration:g}: give 2 to 60 s")
    payload = _payload(args.payload)
    options = {"payload": payload} if payload else {}
    with tempfile.TemporaryDirectory(prefix="identify-") as folder, \
            VirtualController(robot=args.robot, programs_dir=folder, clock="lockstep", period=period,
                              plant="dynamics", drive_options=options) as cabinet:
        session = cabinet.connect()
        for name, extra in (("take_control", {}), ("servo_on", {}), ("set_mode", {"mode": "T2"}),
                            ("enabling", {"state": "enabled"})):
            _ok(session, name, **extra)
        plan = _ok(session, "identify_load", duration=args.duration)
        print(f"identify-load    moving axes {', '.join(f'J{a}' for a in plan['axes'])} in the pose "
              f"{plan['pose']} deg for {plan['seconds']:.1f} s")
        while cabinet.kernel_state() == "jogging":
            _ok(session, "enabling", state="enabled")     # the operator holds the switch
            end = cabinet.time + ENABLING_REFRESH
            cabinet.run_until(lambda: cabinet.time >= end - 1e-9 or cabinet.kernel_state() != "jogging", 1.0)
        result = _ok(session, "load_identification")
    cog, std = result["cog_mm"], result["cog_std_mm"]
    print(f"mass             {result['mass']:.3f} +- {result['mass_std']:.4f} kg")
    print("centre of gravity " + ", ".join(f"{n} {v:.1f} +- {s:.2f}" for n, v, s in zip("xyz", cog, std))
          + " mm on the flange")
    inertia = result["inertia"]
    print("inertia          " + ("not identifiable from this run (give it by hand where it matters)"
                                 if inertia is None else f"{inertia} kg m^2 (ixx iyy izz ixy ixz iyz)"))
    print(f"residual         {result['residual_rms_nm']} N m rms per axis")
    print(f"use              {result['load']}")
    return 0
