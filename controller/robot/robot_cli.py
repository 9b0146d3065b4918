"""``controller fk`` / ``ik`` / ``robot urdf|import|list|show``: kinematics and robot files by hand.

This module is the CLI edge of the robot package: it converts mm and degrees to SI and back.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from controller.cli_support import UsageError, finite_float
from controller.motion.rotations import matrix_to_pose, pose_to_matrix
from controller.robot import load_robot
from controller.robot.kinematics_closed import BRANCH_LABELS


def register(subparsers: argparse._SubParsersAction) -> None:
    fk = subparsers.add_parser("fk", help="forward kinematics: joints (deg) -> TCP pose (mm, deg)")
    fk.add_argument("joints", nargs="*", type=finite_float, metavar="J",
                    help="the six joint values J1 J2 J3 J4 J5 J6 in degrees")
    fk.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    fk.set_defaults(func=_run_fk)

    ik = subparsers.add_parser(
        "ik", help="inverse kinematics: TCP pose (mm, deg) -> every joint solution within limits")
    ik.add_argument("pose", nargs=6, type=finite_float, metavar="P",
                    help="X Y Z in mm and RX RY RZ in degrees (RPY Z-Y-X)")
    ik.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    ik.add_argument("--near", nargs=6, type=finite_float, metavar="J",
                    help="joints (deg) to pick the nearest solution to (default: the robot's home)")
    ik.set_defaults(func=_run_ik)

    robot = subparsers.add_parser("robot", help="robot description tools")
    robot_sub = robot.add_subparsers(dest="robot_command", metavar="ACTION", required=True)
    urdf = robot_sub.add_parser("urdf", help="export the robot as URDF (Pinocchio and ROS read it)")
    urdf.add_argument("robot", nargs="?", default="sr4c", help="robot name or robot file (default: sr4c)")
    urdf.add_argument("-o", "--output", help="file to write (atomically); standard output by default")
    urdf.set_defaults(func=_run_urdf)
    imp = robot_sub.add_parser("import", help="write a robot file from a serial six-axis URDF "
                               "(limits, inertials, axes; detects the OPW or UR closed form)")
    imp.add_argument("urdf", help="the URDF file (plain URDF; run xacro first for .xacro)")
    imp.add_argument("--name", help="the robot's name (default: the URDF's robot name)")
    imp.add_argument("-o", "--output", help="robot file to write (default: NAME.yaml here)")
    imp.add_argument("--force", action="store_true", help="replace an existing output file")
    imp.set_defaults(func=_run_import)
    lst = robot_sub.add_parser("list", help="the shipped robots: name, IK family, payload, source")
    lst.set_defaults(func=_run_list)
    show = robot_sub.add_parser("show", help="one robot: its IK, joint limits and speeds, tool, base")
    show.add_argument("robot", help="robot name or robot file")
    show.set_defaults(func=_run_show)


def format_pose(T: np.ndarray) -> str:
    """A (4, 4) pose in metres as ``X Y Z RX RY RZ`` in mm and degrees."""
    pose = matrix_to_pose(T)
    return " ".join(f"{v:9.3f}" for v in np.concatenate([pose[:3] * 1e3, np.degrees(pose[3:])]))


def parse_pose(values: list[float]) -> np.ndarray:
    """``X Y Z RX RY RZ`` in mm and degrees to a (4, 4) pose in metres."""
    v = np.asarray(values, dtype=float)
    return pose_to_matrix(np.concatenate([v[:3] * 1e-3, np.radians(v[3:])]))


def _run_fk(args: argparse.Namespace) -> int:
    if len(args.joints) != 6:
        raise UsageError(f"six joint values are needed (J1 J2 J3 J4 J5 J6 in degrees), got "
                         f"{len(args.joints)}")
    robot = load_robot(args.robot)
    q = np.radians(args.joints)
    lim = robot.limits
    for i in np.flatnonzero((q < lim.lower - 1e-9) | (q > lim.upper + 1e-9)):
        print(f"controller fk: warning: {robot.joint_names[i]} = {args.joints[i]:g} deg is outside "
              f"its limits {np.degrees(lim.lower[i]):g} to {np.degrees(lim.upper[i]):g} deg; "
              "the robot cannot reach this pose with these joints", file=sys.stderr)
    T = robot.fk(q)
    print("        X         Y         Z        RX        RY        RZ   (mm, deg)")
    print(format_pose(T))
    return 0


def _run_ik(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    T = parse_pose(args.pose)
    q_near = robot.home if args.near is None else np.radians(args.near)
    best = robot.ik_nearest(T, q_near)  # raises IKError saying why when there is no solution
    if robot.closed_form is None:       # one solution, the numeric IK's from --near
        print(f"1 solution (the {robot.ik_description.split(':')[0]}, started at --near: other "
              "configurations may exist)")
        print("         J1        J2        J3        J4        J5        J6   (deg)")
        print("* " + " ".join(f"{v:9.3f}" for v in np.degrees(best)))
        return 0
    flags = robot.ik_all(T, q_ref=q_near)
    cands = flags.candidates
    valid = np.flatnonzero(cands.valid[0])
    print(f"{len(valid)} solution(s) within limits; * = nearest to "
          f"({', '.join(f'{v:g}' for v in np.degrees(q_near))}) deg")
    print("         J1        J2        J3        J4        J5        J6   (deg)  configuration")
    seen: list[np.ndarray] = []
    for m in valid:
        q = cands.q[0, m]
        if any(np.max(np.abs(q - s)) <= 1e-9 for s in seen):
            continue
        seen.append(q)
        b = int(cands.branch[m])
        notes = [name for name, mask in (("wrist-singular", flags.singular_wrist),
                                         ("elbow-singular", flags.singular_elbow),
                                         ("shoulder-singular", flags.singular_shoulder)) if mask[b]]
        mark = "*" if np.array_equal(q, best) else " "
        row = " ".join(f"{v:9.3f}" for v in np.degrees(q))
        print(f"{mark} {row}   {BRANCH_LABELS[b]}{'  ' + ', '.join(notes) if notes else ''}")
    return 0


def _run_urdf(args: argparse.Namespace) -> int:
    from controller.robot.urdf import robot_to_urdf, write_urdf

    from controller.outputs import check_writable

    robot = load_robot(args.robot)
    if args.output:
        check_writable(args.output, "-o")
        path = write_urdf(robot, args.output)
        print(f"wrote {path}", file=sys.stderr)
    else:
        sys.stdout.write(robot_to_urdf(robot))
    return 0


def _run_import(args: argparse.Namespace) -> int:
    from pathlib import Path

    from controller.outputs import check_writable, write_atomic
    from controller.robot.urdf_import import import_urdf

    if args.name is not None and not (0 < len(args.name) <= 64 and args.name.isprintable()):
        raise UsageError("--name must be 1 to 64 printable characters")
    text, robot = import_urdf(args.urdf, args.name)
    out = Path(args.output) if args.output else Path(_slug(robot.name) + ".yaml")
    if out.exists() and not args.force:
        raise UsageError(f"{out} exists: give --force to replace it or -o for another file")
    check_writable(out, "-o")
    write_atomic(out, text)
    print(f"wrote {out}: {robot.name}, {robot.ik_description}", file=sys.stderr)
    return 0


def _slug(name: str) -> str:
    """A file name for a robot name: letters, digits and underscores, lower case."""
    slug = "".join(c if c.isalnum() else "_" for c in name.lower()).strip("_")
    return slug or "robot"


def _run_list(args: argparse.Namespace) -> int:
    from controller.robot.description import ROBOTS_DIR

    print(f"{'NAME':14} {'ROBOT':18} {'IK':8} {'PAYLOAD':>8}  DESCRIPTION")
    for path in sorted(ROBOTS_DIR.glob("*.yaml")):
        robot = load_robot(path)
        payload = robot.description.rated_payload
        kg = "-" if payload is None else f"{payload:g} kg"
        print(f"{path.stem:14} {robot.name:18} {robot.ik_family:8} {kg:>8}  {robot.description.description}")
    return 0


def _run_show(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    d = robot.description
    print(f"{robot.name}: {d.description}")
    print(f"file: {d.source}")
    if d.rated_payload is not None:
        print(f"rated payload: {d.rated_payload:g} kg")
    print(f"IK: {robot.ik_description}")
    print("joint        min       max   speed deg/s   accel deg/s^2   gear")
    for j in robot.joints:
        print(f"{j.name:8} {np.degrees(j.lower):8.2f}  {np.degrees(j.upper):8.2f}   {np.degrees(j.max_velocity):11.1f}"
              f"   {np.degrees(j.max_acceleration):13.1f}   {j.gear_ratio:g}")
    print(f"home (deg): {' '.join(f'{v:.2f}' for v in np.degrees(robot.home))}")
    print(f"tool (mm, deg): {format_pose(robot.flange2tcp).strip()}")
    print(f"base (mm, deg): {format_pose(robot.world2base).strip()}")
    print(f"max TCP speed: {d.max_tcp_speed * 1e3:g} mm/s")
    return 0
