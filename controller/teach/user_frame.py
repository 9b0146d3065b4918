"""User frame calibration by three points: origin, a point on +X, a point in the XY plane.

The operator touches, with a calibrated tool, the frame's origin, a point on its +X axis and a
point of its XY plane on the +Y side (vendor pendants call it "3-point" or "three point user
frame"). The frame's X axis runs from the origin to the X point; Z is perpendicular to the plane
of the three points, on the side that makes the third point's Y positive.

More points known to lie in the XY plane may be given: the plane is then fitted to all of them by
least squares (the first two points still fix the X direction within it) and the report says how
far each point lies from the fitted plane.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller.motion.rotations import matrix_to_pose
from controller.teach.checks import point, points

#: Least distance [m] between the origin and each of the other two points.
MIN_DISTANCE = 0.005
#: Warn when the origin and a point are closer than this [m]: a touch error of 0.5 mm then
#: turns the axis by more than 0.5 deg.
SHORT_DISTANCE = 0.050
#: Least angle [rad] between the X direction and the direction to the XY-plane point.
MIN_ANGLE = np.radians(5.0)


@dataclass(frozen=True)
class FrameCalibration:
    """The result of a user frame calibration.

    Attributes
    ----------
    world2frame : ndarray, shape (4, 4)
        The user frame in the world [m].
    x_distance, y_distance : float
        Distances [m] of the X point and the XY-plane point from the origin.
    orthogonality : float
        How far [rad] the angle X point - origin - Y point is from 90 deg (0 when the third
        point was touched on the Y axis itself; it only needs to lie in the plane).
    plane_errors : ndarray, shape (M,)
        Distance [m] of every point (origin, X point, plane points) from the fitted XY plane;
        zeros with exactly three points.
    warning : str or None
        Why the frame may be imprecise (points too close together), else None.
    """

    world2frame: np.ndarray
    x_distance: float
    y_distance: float
    orthogonality: float
    plane_errors: np.ndarray
    warning: str | None = None

    @property
    def warn(self) -> bool:
        return self.warning is not None

    @property
    def max_plane_error_mm(self) -> float:
        return float(np.max(self.plane_errors)) * 1e3

    def summary(self) -> str:
        """One line for people, in mm and degrees."""
        x, y, z = self.world2frame[:3, 3] * 1e3
        rx, ry, rz = np.degrees(matrix_to_pose(self.world2frame)[3:])
        text = (f"frame origin x={x:.3f} y={y:.3f} z={z:.3f} mm, rotation rx={rx:.3f} ry={ry:.3f} "
                f"rz={rz:.3f} deg; X point at "
                f"{self.x_distance * 1e3:.1f} mm, Y point at {self.y_distance * 1e3:.1f} mm, "
                f"{np.degrees(self.orthogonality):.2f} deg off square; "
                f"max plane error {self.max_plane_error_mm:.3f} mm")
        return text + (f"; warning: {self.warning}" if self.warning else "")


def calibrate_frame(origin, on_x, in_xy, more_in_xy=None) -> FrameCalibration:
    """The user frame ``world2frame`` from three (or more) touched points.

    Parameters
    ----------
    origin : array_like, shape (3,)
        The frame's origin in the world [m].
    on_x : array_like, shape (3,)
        A point on the frame's +X axis [m].
    in_xy : array_like, shape (3,)
        A point in the frame's XY plane with positive Y [m].
    more_in_xy : array_like, shape (M, 3), optional
        More points of the XY plane [m]; the plane is then a least-squares fit.

    Returns
    -------
    FrameCalibration

    Raises
    ------
    ValueError
        A bad shape or a non-finite value (naming the argument), points closer than
        :data:`MIN_DISTANCE` to the origin, or the three points (nearly) on one line.
    """
    o, px, py = point(origin, "origin"), point(on_x, "on_x"), point(in_xy, "in_xy")
    extra = points(more_in_xy if more_in_xy is not None else np.zeros((0, 3)), "more_in_xy")
    vx, vy = px - o, py - o
    dx, dy = float(np.linalg.norm(vx)), float(np.linalg.norm(vy))
    for name, d in (("on_x", dx), ("in_xy", dy)):
        if d < MIN_DISTANCE:
            raise ValueError(f"{name} is only {d * 1e3:.2f} mm from the origin: touch it at "
                             f"least {MIN_DISTANCE * 1e3:g} mm away (100 mm or more is best)")
    angle = float(np.arccos(np.clip(vx @ vy / (dx * dy), -1.0, 1.0)))
    if min(angle, np.pi - angle) < MIN_ANGLE:
        raise ValueError(f"in_xy lies {np.degrees(min(angle, np.pi - angle)):.1f} deg from the X "
                         "axis: touch the third point well to the +Y side of the X axis")
    x = vx / dx
    z = np.cross(vx, vy)
    z /= np.linalg.norm(z)
    all_points = np.vstack([o, px, py, extra])
    if len(extra):
        centre = all_points.mean(axis=0)
        normal = np.linalg.svd(all_points - centre)[2][-1]
        z = normal if normal @ z >= 0 else -normal
        x = x - (x @ z) * z
        x /= np.linalg.norm(x)
        plane_errors = np.abs((all_points - centre) @ z)
        origin_in_plane = o - ((o - centre) @ z) * z
    else:
        plane_errors = np.zeros(3)
        origin_in_plane = o
    world2frame = np.eye(4)
    world2frame[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    world2frame[:3, 3] = origin_in_plane
    warning = None
    if min(dx, dy) < SHORT_DISTANCE:
        warning = (f"the points are only {min(dx, dy) * 1e3:.1f} mm apart: touch them at least "
                   f"{SHORT_DISTANCE * 1e3:g} mm from the origin for a precise frame")
    return FrameCalibration(world2frame, dx, dy, abs(np.pi / 2 - angle), plane_errors, warning)
