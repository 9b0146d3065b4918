"""Point-table values as poses: CART/JOINT/TOOL/FRAME rows (mm, deg) to SI matrices, arm
configurations (CONF=FUN), and the reachability test the checker and the interpreter share.
"""

from __future__ import annotations

import re

import numpy as np

from controller.errors import KinematicsError
from controller.motion.rotations import matrix_to_pose, pose_to_matrix, rotation_angle
from controller.robot.kinematics_closed import branch_parts

CONF_RE = re.compile(r"^[FB][UD][NF]$")
CONF_HELP = ("three letters: shoulder F(ront)/B(ack), elbow U(p)/D(own), wrist N(o flip)/F(lip), "
             "as in CONF=FUN")
#: A point's JOINT and CART values must agree within this (what a taught point rounds to).
AGREE_POSITION = 1e-3   # m
AGREE_ANGLE = np.radians(0.5)


def cart_to_matrix(values: list[float]) -> np.ndarray:
    """``(x, y, z, rx, ry, rz)`` in mm and degrees to a (4, 4) pose in metres."""
    v = np.asarray(values, dtype=float)
    return pose_to_matrix(np.concatenate([v[:3] * 1e-3, np.radians(v[3:])]))


def matrix_to_cart(T: np.ndarray) -> np.ndarray:
    """A (4, 4) pose in metres to ``(x, y, z, rx, ry, rz)`` (6,) in mm and degrees."""
    p = matrix_to_pose(T)
    return np.concatenate([p[:3] * 1e3, np.degrees(p[3:])])


def conf_label(code: str) -> str:
    """``"FUN"`` -> ``"front up noflip"`` (the kinematics' branch names)."""
    return " ".join((("front", "back")[code[0] == "B"], ("up", "down")[code[1] == "D"],
                     ("noflip", "flip")[code[2] == "F"]))


def branch_code(b: int) -> str:
    s, e, w = branch_parts(b)
    return "FB"[s] + "UD"[e] + "NF"[w]


class Reach:
    """Reachability and arm configurations of TCP poses for one robot (its closed-form IK)."""

    def __init__(self, robot):
        self.robot = robot

    def solutions(self, world2tcp: np.ndarray, tool: np.ndarray | None) -> np.ndarray:
        """Every joint solution within the limits, (K, 6) [rad]."""
        return self.robot.ik_all(world2tcp, tool=tool).solutions()

    def reachable_configurations(self, world2tcp: np.ndarray,
                                 tool: np.ndarray | None) -> list[str]:
        """CONF codes (``"FUN"``, ...) of the configurations that reach the pose within limits."""
        try:
            cands = self.robot.ik_all(world2tcp, tool).candidates
        except KinematicsError:       # an arm without closed form has no configuration names
            return []
        return sorted({branch_code(int(b)) for b in cands.branch[cands.valid[0]]})

    def configuration_of(self, q: np.ndarray) -> str | None:
        """CONF code of joints ``q`` (6,) [rad], or None for an arm without closed form."""
        try:
            return branch_code(self.robot.branch_of(np.asarray(q, dtype=float)))
        except KinematicsError:
            return None

    def solutions_by_conf(self, world2tcp: np.ndarray,
                          tool: np.ndarray | None) -> dict[str, np.ndarray]:
        """For one pose: per reachable CONF code, its solution (6,) [rad] nearest the robot's
        home. Empty when out of reach; an arm without closed form gives ``{"": q}``."""
        try:
            cands = self.robot.ik_all(world2tcp, tool).candidates
        except KinematicsError:
            q = self.solutions(world2tcp, tool)
            return {"": q[0]} if len(q) else {}
        out: dict[str, np.ndarray] = {}
        best: dict[str, float] = {}
        home = self.robot.home
        for m in np.flatnonzero(cands.valid[0]):
            code = branch_code(int(cands.branch[m]))
            q = cands.q[0, m]
            d = float(np.sum((q - home) ** 2))
            if code not in best or d < best[code]:
                out[code], best[code] = q, d
        return out

    def configurations_of_joints(self, q: np.ndarray) -> list[str | None]:
        """CONF codes of joints ``q`` (N, 6) [rad] (None each for an arm without closed form)."""
        if len(q) == 0:
            return []
        try:
            return [branch_code(int(b)) for b in np.atleast_1d(self.robot.branch_of(q))]
        except KinematicsError:
            return [None] * len(q)

    def configurations_of_poses(self, world2tcp: np.ndarray,
                                tool: np.ndarray | None) -> list[set[str]]:
        """For N poses (N, 4, 4): the set of CONF codes reaching each within the limits (empty:
        out of reach). An arm without closed form gives ``{""}`` for a reachable pose."""
        if len(world2tcp) == 0:
            return []
        try:
            cands = self.robot.ik_all(world2tcp, tool).candidates
        except KinematicsError:
            return [{""} if len(self.solutions(T, tool)) else set() for T in world2tcp]
        codes = [branch_code(int(b)) for b in cands.branch]
        return [{codes[m] for m in np.flatnonzero(row)} for row in cands.valid]

    def disagreements(self, q: np.ndarray, world2tcp: np.ndarray,
                      tool: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """Distances [m] and angles [rad] between FK of ``q`` (N, 6) and ``world2tcp`` (N, 4, 4)."""
        T = self.robot.fk(np.asarray(q, dtype=float).reshape(-1, 6), tool=tool)
        return (np.linalg.norm(T[:, :3, 3] - world2tcp[:, :3, 3], axis=1),
                np.asarray(rotation_angle(T[:, :3, :3], world2tcp[:, :3, :3])).reshape(-1))

    def disagreement(self, q: np.ndarray, world2tcp: np.ndarray,
                     tool: np.ndarray | None) -> tuple[float, float]:
        """Distance [m] and angle [rad] between FK of ``q`` and ``world2tcp``."""
        T = self.robot.fk(np.asarray(q, dtype=float), tool=tool)
        return (float(np.linalg.norm(T[:3, 3] - world2tcp[:3, 3])),
                float(rotation_angle(T[:3, :3], world2tcp[:3, :3])))
