"""Motion planning: motion requests -> time-sampled joint trajectories."""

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

__all__ = [
    "FINE", "CartesianTarget", "JointTarget", "MotionRequest", "MoveC", "MoveJ", "MoveL", "MoveS",
    "SourceRef", "Zone",
]
