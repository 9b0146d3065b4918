"""``controller fk`` / ``controller ik`` / ``controller robot``: kinematics by hand (mm, deg)."""

from __future__ import annotations

import argparse

import numpy as np

from controller.motion.rotations import matrix_to_pose
from controller.robot import load_robot


def register(subparsers: argparse._SubParsersAction) -> None:
    fk = subparsers.add_parser("fk", help="forward kinematics: joints (deg) -> TCP pose (mm, deg)")
    fk.add_argument("joints", nargs=6, type=float, metavar="J", help="joint values J1..J6 in degrees")
    fk.add_argument("--robot", default="sr4c", help="robot name or robot file (default: sr4c)")
    fk.set_defaults(func=_run_fk)


def format_pose(T: np.ndarray) -> str:
    """A (4, 4) pose in metres as ``X Y Z RX RY RZ`` in mm and degrees."""
    pose = matrix_to_pose(T)
    return " ".join(f"{v:9.3f}" for v in np.concatenate([pose[:3] * 1e3, np.degrees(pose[3:])]))


def _run_fk(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    T = robot.fk(np.radians(args.joints))
    print("        X         Y         Z        RX        RY        RZ   (mm, deg)")
    print(format_pose(T))
    return 0
