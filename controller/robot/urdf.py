"""URDF export of a robot: the same kinematic chain for ROS tools and Pinocchio's own loader.

Links: ``world`` → (fixed, the robot file's base) ``base_link`` → ``link1`` … ``link6`` (revolute
joints ``J1`` … ``J6`` about their local z, carrying the DH zero offsets in their origins, so the
URDF joint value is the controller's ``q``) → (fixed) ``flange`` → (fixed, the tool) ``tcp``.
Lengths in metres, angles in radians (URDF's units). Each ``linkN`` carries the robot file's
inertial data (mass, centre of mass, inertia about it, moved from the DH frame into the link's
frame) and simple ``visual`` cylinders along its DH offsets (``d`` along z, then ``a`` along x)
and around its joint axis, so RViz and other URDF viewers show the arm; Pinocchio's own loader
reads it back to the same kinematics and masses (tested). Each joint's gear ratio goes into a
``<transmission>`` (ROS's SimpleTransmission), and what a URDF has no element for (accelerations,
jerks, encoders, the drives' other data, friction, switches, home, Cartesian limits) into one
``<robot_file_data>`` element (JSON, file units) that URDF readers skip, so ``controller robot
import`` gives back the whole robot file.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING
from xml.sax.saxutils import escape, quoteattr

import yaml

import numpy as np

from controller.files_safe import load_yaml
from controller.motion.rotations import matrix_to_rpy
from controller.outputs import write_atomic
from controller.robot.pinocchio_model import (FLANGE_FRAME, TCP_FRAME, dh_link_transforms, dh_placements,
                                              link_inertia_in_joint_frame)

if TYPE_CHECKING:
    from controller.robot.model import RobotModel


def _origin(T: np.ndarray) -> str:
    xyz = " ".join(f"{v:.17g}" for v in T[:3, 3])
    rpy = " ".join(f"{v:.17g}" for v in matrix_to_rpy(T[:3, :3]))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


#: Radius [m] of the cylinders drawn for links 1..6 (a display choice, not a dimension of the arm).
LINK_RADII = (0.06, 0.05, 0.045, 0.04, 0.035, 0.03)
_MIN_SEGMENT = 1e-6   # [m] DH offsets shorter than this get no cylinder


def _xyz(v) -> str:
    return " ".join(f"{x:.17g}" for x in v)


def _cylinder(radius: float, length: float, xyz, rpy=(0.0, 0.0, 0.0)) -> list[str]:
    return ["    <visual>", f'      <origin xyz="{_xyz(xyz)}" rpy="{_xyz(rpy)}"/>',
            f'      <geometry><cylinder radius="{radius:.6g}" length="{length:.17g}"/></geometry>',
            '      <material name="arm"/>', "    </visual>"]


def _link(name: str, joint, link_T: np.ndarray, radius: float) -> list[str]:
    """``<link>`` with its inertial element and its cylinders (joint housing, d along z, a along x)."""
    mass, com, inertia = link_inertia_in_joint_frame(joint.link, link_T)
    (ixx, ixy, ixz), (_, iyy, iyz), (_, _, izz) = inertia
    lines = [f'  <link name="{name}">', "    <inertial>", f'      <origin xyz="{_xyz(com)}" rpy="0 0 0"/>',
             f'      <mass value="{mass:.17g}"/>',
             f'      <inertia ixx="{ixx:.17g}" ixy="{ixy:.17g}" ixz="{ixz:.17g}" iyy="{iyy:.17g}" '
             f'iyz="{iyz:.17g}" izz="{izz:.17g}"/>', "    </inertial>"]
    lines += _cylinder(radius, 2 * radius, (0.0, 0.0, 0.0))   # the joint's housing, about its axis
    d, a = link_T[2, 3], link_T[0, 3]   # Trans(0,0,d) Trans(a,0,0): d along z, then a along x
    if abs(d) > _MIN_SEGMENT:
        lines += _cylinder(radius * 0.8, abs(d), (0.0, 0.0, d / 2))
    if abs(a) > _MIN_SEGMENT:
        lines += _cylinder(radius * 0.8, abs(a), (a / 2, 0.0, d), (0.0, np.pi / 2, 0.0))
    lines.append("  </link>")
    return lines


def robot_to_urdf(robot: "RobotModel") -> str:
    """The robot as URDF text (UTF-8 XML)."""
    placements, joint6_to_flange = dh_placements(robot.dh, np.eye(4))
    lines = ['<?xml version="1.0" encoding="utf-8"?>',
             f"<!-- {robot.name}: exported by `controller robot urdf` from {robot.description.source} -->",
             f"<robot name={quoteattr(robot.name)}>",
             '  <material name="arm"><color rgba="0.95 0.55 0.1 1"/></material>',
             '  <link name="world"/>', '  <link name="base_link">']
    lines += _cylinder(0.08, 0.02, (0.0, 0.0, 0.01)) + ["  </link>"]
    lines += ['  <joint name="base_joint" type="fixed">', '    <parent link="world"/>',
              '    <child link="base_link"/>', f"    {_origin(robot.world2base)}", "  </joint>"]
    parent = "base_link"
    links = zip(placements, robot.joints, dh_link_transforms(robot.dh), LINK_RADII)
    for i, (placement, joint, link_T, radius) in enumerate(links, start=1):
        child = f"link{i}"
        effort = joint.drive.peak_torque * joint.gear_ratio
        lines += _link(child, joint, link_T, radius)
        lines += [f"  <joint name={quoteattr(joint.name)} type=\"revolute\">",
                  f'    <parent link="{parent}"/>', f'    <child link="{child}"/>',
                  f"    {_origin(placement)}", '    <axis xyz="0 0 1"/>',
                  f'    <limit lower="{joint.lower:.17g}" upper="{joint.upper:.17g}" '
                  f'effort="{effort:.6g}" velocity="{joint.max_velocity:.17g}"/>', "  </joint>"]
        parent = child
    for joint in robot.joints:   # ROS's SimpleTransmission: the gear ratio, read back by import
        lines += [f"  <transmission name={quoteattr(joint.name + '_transmission')}>",
                  "    <type>transmission_interface/SimpleTransmission</type>",
                  f"    <joint name={quoteattr(joint.name)}/>",
                  f"    <actuator name={quoteattr(joint.name + '_motor')}>"
                  f"<mechanicalReduction>{joint.gear_ratio:.17g}</mechanicalReduction></actuator>",
                  "  </transmission>"]
    for name, fixed_parent, T in ((FLANGE_FRAME, parent, joint6_to_flange),
                                  (TCP_FRAME, FLANGE_FRAME, robot.flange2tcp)):
        lines += [f'  <link name="{name}"/>', f'  <joint name="{name}_joint" type="fixed">',
                  f'    <parent link="{fixed_parent}"/>', f'    <child link="{name}"/>',
                  f"    {_origin(T)}", "  </joint>"]
    extras = robot_file_extras(robot)
    if extras:
        lines.append(f"  <robot_file_data>{escape(json.dumps(extras, sort_keys=True))}</robot_file_data>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


#: The robot-file keys a URDF has no element for, top level and per joint.
EXTRA_KEYS = ("description", "rated_payload", "home", "max_tcp_speed", "max_tcp_acceleration",
              "max_tcp_jerk", "max_orientation_speed")
EXTRA_JOINT_KEYS = ("max_acceleration", "max_jerk", "encoder_increments", "drive", "friction",
                    "gear_efficiency", "switches")


def robot_file_extras(robot: "RobotModel") -> dict:
    """The robot file's values a URDF has no element for (file units), read from its file; {}
    for a robot that did not come from a readable file."""
    try:
        raw = load_yaml(Path(robot.description.source).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError, UnicodeDecodeError):
        return {}
    if not isinstance(raw, dict) or not isinstance(raw.get("joints"), list):
        return {}
    out = {k: raw[k] for k in EXTRA_KEYS if k in raw}
    out["joints"] = [{k: row[k] for k in EXTRA_JOINT_KEYS if isinstance(row, dict) and k in row}
                     for row in raw["joints"]]
    for row in out["joints"]:
        if isinstance(row.get("drive"), dict):   # the peak torque travels as the URDF's effort
            row["drive"] = {k: v for k, v in row["drive"].items() if k != "peak_torque"}
    return out


def write_urdf(robot: "RobotModel", path: str | Path) -> Path:
    """Write the URDF atomically (temporary file, fsync, rename); returns the path."""
    path = Path(path)
    text = robot_to_urdf(robot)
    write_atomic(path, text)
    return path
