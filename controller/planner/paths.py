"""From motion requests to Cartesian path geometry: the moves of a group, their segments,
the zones' blends and the IK grid along the whole path.

Targets given as joints become poses by forward kinematics; every pose is ``world2tcp``
(4, 4) [m] with the move's tool.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controller.errors import PlanningError
from controller.motion.nurbs import NurbsCurve
from controller.motion.rotations import matrix_to_quaternion
from controller.planner.blend import Blend
from controller.planner.geometry import (Arc, CompositePath, Line, Orientation, Rotation, Segment,
                                         Spline, Trimmed, relative_rotvec)
from controller.planner.requests import (JointTarget, MotionRequest, MoveC, MoveJ, MoveL, MoveS,
                                         Target)
from controller.robot import RobotModel

ROTATION_RHO = 0.1
"""Arc-length scale of a pure re-orientation [m/rad]: its path coordinate is rho * angle."""
_ORIENT_EPS = 1e-6   # a MOVS point's rotation vector scale in the 6-D interpolation [m/rad]


@dataclass
class Move:
    """One move of a group, resolved: its request, label, tool, start and end poses, segment."""

    request: MotionRequest
    label: str
    tool: np.ndarray
    start: np.ndarray       # world2tcp (4, 4)
    end: np.ndarray         # world2tcp (4, 4)
    segment: Segment | None = None


def label_of(req: MotionRequest) -> str:
    """Short text of a request for messages: its source text, or ``"MOVL P3"``."""
    if req.source is not None and req.source.text:
        return req.source.text.strip()
    kind = {MoveJ: "MOVJ", MoveL: "MOVL", MoveC: "MOVC", MoveS: "MOVS"}[type(req)]
    if isinstance(req, MoveS):
        names = " ".join(p.name for p in req.points if p.name)
    elif isinstance(req, MoveC):
        names = " ".join(n for n in (req.via.name, req.target.name) if n)
    else:
        names = req.target.name
    return f"{kind} {names}".strip()


def tool_of(robot: RobotModel, req: MotionRequest) -> np.ndarray:
    """The flange2tcp (4, 4) a request moves with: its own tool, else the robot file's."""
    return robot.flange2tcp if req.tool is None else np.asarray(req.tool, dtype=float)


class PathBuilder:
    """Builds a group's geometry for one robot; ``grid_step`` [m] spaces the IK grid."""

    def __init__(self, robot: RobotModel, grid_step: float = 1e-3):
        self.robot = robot
        self.grid_step = float(grid_step)

    def pose(self, target: Target, tool: np.ndarray) -> np.ndarray:
        """``world2tcp`` (4, 4) of a target (joint targets by forward kinematics)."""
        if isinstance(target, JointTarget):
            return self.robot.fk(np.asarray(target.q, dtype=float), tool)
        return np.asarray(target.pose, dtype=float)

    def build_moves(self, reqs: list, q0: np.ndarray, tool: np.ndarray) -> list[Move]:
        """The moves of a group from joints q0 (6,), each with its segment."""
        start = self.robot.fk(q0, tool)
        moves = []
        for r in reqs:
            label = label_of(r)
            if isinstance(r, MoveS):
                end = self.pose(r.points[-1], tool)
            else:
                end = self.pose(r.target, tool)
            m = Move(r, label, tool, start, end)
            m.segment = self.segment(m)
            moves.append(m)
            start = end
        return moves

    def segment(self, m: Move) -> Segment:
        r = m.request
        p0, p1 = m.start[:3, 3], m.end[:3, 3]
        q0 = matrix_to_quaternion(m.start[:3, :3])
        q1 = matrix_to_quaternion(m.end[:3, :3])
        if isinstance(r, MoveL):
            if np.linalg.norm(p1 - p0) < 1e-6:
                return Rotation(p0, q0, q1, ROTATION_RHO)
            return Line(p0, p1, Orientation.slerp(q0, q1, float(np.linalg.norm(p1 - p0))))
        if isinstance(r, MoveC):
            via = self.pose(r.via, m.tool)[:3, 3]
            return Arc(p0, via, p1, lambda L: Orientation.slerp(q0, q1, L), move=m.label,
                       source=r.source)
        return self.spline(m, q0)

    def spline(self, m: Move, q0: np.ndarray) -> Segment:
        r = m.request
        poses = np.array([self.pose(p, m.tool) for p in r.points])
        P = poses[:, :3, 3]
        Q = matrix_to_quaternion(poses[:, :3, :3])
        if np.linalg.norm(P[0] - m.start[:3, 3]) > 1e-9:
            P = np.vstack([m.start[:3, 3], P])
            Q = np.vstack([q0, Q])
        else:
            Q[0] = q0
        R = relative_rotvec(q0[None, :], Q)
        if np.max(np.linalg.norm(R, axis=1)) > 0.95 * np.pi:
            raise PlanningError("the points' orientations differ by more than 171 deg from the "
                                "start; split the MOVS into shorter ones", reason="invalid",
                                move=m.label, source=r.source)
        if P.shape[0] < 2:
            raise PlanningError("a MOVS needs at least one point other than the start",
                                reason="invalid", move=m.label, source=r.source)
        try:
            if r.mode == "control":
                pos = NurbsCurve.from_control_points(P)
                rot = NurbsCurve(R, degree=pos.degree, knots=pos.knots)
            else:
                six = NurbsCurve.interpolate(np.hstack([P, _ORIENT_EPS * R]))
                pos = NurbsCurve(six.points[:, :3], degree=six.degree, knots=six.knots)
                rot = NurbsCurve(six.points[:, 3:] / _ORIENT_EPS, degree=six.degree, knots=six.knots)
        except Exception as exc:   # CurveError from the motion library, with its reason
            raise PlanningError(f"no spline through these points: {exc}", reason="invalid",
                                move=m.label, source=r.source) from exc
        return Spline(pos, rot, q0)

    def composite(self, moves: list[Move]) -> tuple[CompositePath, list[int]]:
        """Trim at the zones, add blends; returns the path and the piece indices that must stop."""
        n = len(moves)
        radius = np.zeros(max(n - 1, 0))
        for k in range(n - 1):
            a, b = moves[k].segment, moves[k + 1].segment
            z = moves[k].request.zone.radius
            if a.kind == "rotation" or b.kind == "rotation":
                continue
            radius[k] = min(z, 0.5 * a.length, 0.5 * b.length)
        pieces: list[Segment] = []
        owners: list[int] = []
        stops: list[int] = []
        for k, m in enumerate(moves):
            seg = m.segment
            s0 = radius[k - 1] if k > 0 else 0.0
            s1 = seg.length - (radius[k] if k < n - 1 else 0.0)
            if s1 - s0 > 1e-12 or seg.kind == "rotation":
                pieces.append(Trimmed(seg, s0, s1) if (s0 > 0 or s1 < seg.length) else seg)
                owners.append(k)
            if k < n - 1:
                if radius[k] > 1e-9:
                    pieces.append(Blend(seg, radius[k], moves[k + 1].segment, radius[k],
                                        m.end[:3, 3], radius[k]))
                    owners.append(k + 1)
                else:
                    stops.append(len(pieces))          # a corner without a blend: stop there
        return CompositePath(pieces, owners), stops

    def grid(self, path: CompositePath) -> np.ndarray:
        grids = []
        for i, p in enumerate(path.pieces):
            n = max(5, int(math.ceil(p.length / self.grid_step)) + 1)
            grids.append(path.starts[i] + np.linspace(0.0, p.length, n))
        s = np.unique(np.concatenate(grids))
        return s
