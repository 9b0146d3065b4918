"""URDF export of a robot: the same kinematic chain for ROS tools and Pinocchio's own loader.

Links: ``world`` → (fixed, the robot file's base) ``base_link`` → ``link1`` … ``link6`` (revolute
joints ``J1`` … ``J6`` about their local z, carrying the DH zero offsets in their origins, so the
URDF joint value is the controller's ``q``) → (fixed) ``flange`` → (fixed, the tool) ``tcp``.
Lengths in metres, angles in radians (URDF's units). No inertial data: the robot file has none.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING
from xml.sax.saxutils import quoteattr

import numpy as np

from controller.motion.rotations import matrix_to_rpy
from controller.outputs import file_mode
from controller.robot.pinocchio_model import FLANGE_FRAME, TCP_FRAME, dh_placements

if TYPE_CHECKING:
    from controller.robot.model import RobotModel


def _origin(T: np.ndarray) -> str:
    xyz = " ".join(f"{v:.17g}" for v in T[:3, 3])
    rpy = " ".join(f"{v:.17g}" for v in matrix_to_rpy(T[:3, :3]))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def robot_to_urdf(robot: "RobotModel") -> str:
    """The robot as URDF text (UTF-8 XML)."""
    placements, joint6_to_flange = dh_placements(robot.dh, np.eye(4))
    lines = ['<?xml version="1.0" encoding="utf-8"?>',
             f"<!-- {robot.name}: exported by `controller robot urdf` from {robot.description.source} -->",
             f"<robot name={quoteattr(robot.name)}>",
             '  <link name="world"/>', '  <link name="base_link"/>']
    lines += ['  <joint name="base_joint" type="fixed">', '    <parent link="world"/>',
              '    <child link="base_link"/>', f"    {_origin(robot.world2base)}", "  </joint>"]
    parent = "base_link"
    for i, (placement, joint) in enumerate(zip(placements, robot.joints), start=1):
        child = f"link{i}"
        effort = joint.drive.peak_torque * joint.gear_ratio
        lines += [f'  <link name="{child}"/>',
                  f"  <joint name={quoteattr(joint.name)} type=\"revolute\">",
                  f'    <parent link="{parent}"/>', f'    <child link="{child}"/>',
                  f"    {_origin(placement)}", '    <axis xyz="0 0 1"/>',
                  f'    <limit lower="{joint.lower:.17g}" upper="{joint.upper:.17g}" '
                  f'effort="{effort:.6g}" velocity="{joint.max_velocity:.17g}"/>', "  </joint>"]
        parent = child
    for name, fixed_parent, T in ((FLANGE_FRAME, parent, joint6_to_flange),
                                  (TCP_FRAME, FLANGE_FRAME, robot.flange2tcp)):
        lines += [f'  <link name="{name}"/>', f'  <joint name="{name}_joint" type="fixed">',
                  f'    <parent link="{fixed_parent}"/>', f'    <child link="{name}"/>',
                  f"    {_origin(T)}", "  </joint>"]
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def write_urdf(robot: "RobotModel", path: str | Path) -> Path:
    """Write the URDF atomically (temporary file, fsync, rename); returns the path."""
    path = Path(path)
    text = robot_to_urdf(robot)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent or Path("."))
    os.fchmod(fd, file_mode())   # mkstemp makes 0600; the user's umask decides
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
