"""Motion planning: motion requests -> time-sampled joint trajectories.

``Planner(robot, period=0.004).plan(requests, q_start, override=1.0, t1=False) -> Trajectory``;
``iter_plan`` gives the same in chunks. See :mod:`controller.planner.planner`.
"""

from controller.planner.requests import (
    FINE,
    CartesianTarget,
    JointTarget,
    MotionRequest,
    MoveC,
    MoveJ,
    MoveL,
    MoveS,
    SourceRef,
    Zone,
)
from controller.planner.trajectory import Trajectory, TrajectoryWriter, concatenate
from controller.planner.planner import T1_SPEED, Planner

__all__ = [
    "FINE", "CartesianTarget", "JointTarget", "MotionRequest", "MoveC", "MoveJ", "MoveL", "MoveS",
    "SourceRef", "Zone", "Planner", "Trajectory", "TrajectoryWriter", "concatenate", "T1_SPEED",
]
