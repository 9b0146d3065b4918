"""Where the position readout's point is: the active tool's TCP (or the flange) in the active
user frame (or the world), from the pose the controller reports.

The controller's ``pose`` is the robot's own TCP (``get_robot``'s ``tool``) in the world. A
vendor pendant shows the position in the tool and frame the operator jogs with (ABB's "Tool:
tGripper, Wobj: wobjPallet"), and the flange on request; so does this one:
``world2frame⁻¹ · world2tcp · flange2tcp_robot⁻¹ · flange2tool``. The transforms are those of
:mod:`controller.motion.rotations` (RPY Z-Y-X); the edge here is in mm and degrees.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from controller.motion.rotations import matrix_to_pose, pose_to_matrix


def _matrix(name: str, pose: Sequence[float]) -> np.ndarray:
    """(6,) x y z mm, rx ry rz deg -> (4, 4) in m (validated: six finite numbers)."""
    p = np.asarray(pose, dtype=float)
    if p.shape != (6,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{name}: need six finite numbers x y z (mm) rx ry rz (deg), got shape {p.shape}")
    return pose_to_matrix(np.concatenate([p[:3] / 1000.0, np.radians(p[3:])]))


def readout_pose(world2tcp: Sequence[float], flange2robot_tcp: Sequence[float], tool: Sequence[float] | None = None,
                 frame: Sequence[float] | None = None, flange: bool = False) -> np.ndarray:
    """The readout's pose (6,) x y z mm, rx ry rz deg (RPY Z-Y-X).

    Parameters
    ----------
    world2tcp : (6,) the controller's ``pose``: the robot's own TCP in the world
    flange2robot_tcp : (6,) ``get_robot``'s ``tool``: that TCP on the flange
    tool : (6,) the active named tool on the flange (None: the robot's own)
    frame : (6,) the active user frame in the world (None: the world)
    flange : the flange instead of a TCP
    """
    world2flange = _matrix("pose", world2tcp) @ np.linalg.inv(_matrix("robot tool", flange2robot_tcp))
    T = world2flange if flange else world2flange @ _matrix("tool", tool if tool is not None else flange2robot_tcp)
    if frame is not None:
        T = np.linalg.inv(_matrix("frame", frame)) @ T
    p = matrix_to_pose(T)
    return np.concatenate([p[:3] * 1000.0, np.degrees(p[3:])])


def readout_title(tool: str | None, frame: str | None, flange: bool) -> str:
    """The readout's title: which point, in which frame."""
    point = "flange" if flange else f"TCP {tool}" if tool else "TCP"
    return f"{point} in {frame or 'world'}"


def is_pose(values: object) -> bool:
    """Six finite numbers (a tool's or frame's values from ``list_tools``)."""
    return isinstance(values, (list, tuple)) and len(values) == 6 and all(
        isinstance(v, (int, float)) and math.isfinite(v) for v in values)
