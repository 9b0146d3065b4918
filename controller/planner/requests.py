"""Motion requests: what the interpreter asks of the planner, one dataclass per instruction.

These are the seam between ``controller.language`` (which produces them from program text) and
``controller.planner`` (which turns a sequence of them into a Trajectory). Everything is in SI
units and world coordinates: the interpreter has already applied the program's FRAME to its
points and converted mm/deg/% to m/rad/fraction.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Union

import numpy as np

from controller.steps.source import SourceRef

if TYPE_CHECKING:
    from controller.robot.dynamics import Payload


@dataclass(frozen=True)
class JointTarget:
    """A point given as joint values ``q`` (6,) [rad]: exact, no IK needed."""

    q: np.ndarray
    name: str = ""


@dataclass(frozen=True)
class CartesianTarget:
    """A point given as a TCP pose ``world2tcp`` (4, 4) [m].

    ``q_hint`` (6,) [rad], when the point was taught, selects the arm configuration (the IK branch
    nearest to it); ``config`` is an optional configuration name from the program (e.g. ``"FUN"``).
    """

    pose: np.ndarray
    name: str = ""
    q_hint: np.ndarray | None = None
    config: str | None = None


Target = Union[JointTarget, CartesianTarget]


@dataclass(frozen=True)
class Zone:
    """Termination of a move: ``radius`` [m] = 0 is FINE (stop exactly), > 0 blends the corner."""

    radius: float = 0.0

    @property
    def fine(self) -> bool:
        return self.radius <= 0.0


FINE = Zone(0.0)


@dataclass(frozen=True, kw_only=True)
class MotionCommon:
    """Fields every move has.

    acceleration : fraction (0, 1] of the robot's acceleration (and jerk) limits (``ACC=``).
    tool : flange-to-TCP transform (4, 4) [m]; None means the robot file's tool.
    source : where in the program the move was written.
    payload : the load at the flange during the move (the program's ``LOAD``); None is an empty
        flange. The planner slows a move whose joints would need more than their peak torque
        with it (:mod:`controller.planner.torque`).
    """

    zone: Zone = FINE
    acceleration: float = 1.0
    tool: np.ndarray | None = None
    source: SourceRef | None = None
    payload: "Payload | None" = None


@dataclass(frozen=True, kw_only=True)
class MoveJ(MotionCommon):
    """Joint move to ``target``; ``velocity`` is the fraction (0, 1] of joint speed (``VJ=``)."""

    target: Target
    velocity: float = 1.0


@dataclass(frozen=True, kw_only=True)
class MoveL(MotionCommon):
    """Straight-line TCP move to ``target`` at ``speed`` [m/s] (``V=``)."""

    target: Target
    speed: float = 0.1


@dataclass(frozen=True, kw_only=True)
class MoveC(MotionCommon):
    """Circular arc from the current TCP position through ``via`` to ``target`` at ``speed`` [m/s]."""

    via: Target
    target: Target
    speed: float = 0.1


@dataclass(frozen=True, kw_only=True)
class MoveS(MotionCommon):
    """NURBS spline through ``points`` (or with them as control vertices) at ``speed`` [m/s].

    mode : ``"interpolate"`` (the curve passes through the points, the default a person
        teaching points expects) or ``"control"`` (the points are control vertices, as the paper).
    """

    points: tuple[Target, ...] = ()
    speed: float = 0.1
    mode: str = "interpolate"


MotionRequest = Union[MoveJ, MoveL, MoveC, MoveS]
