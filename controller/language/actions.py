"""What the interpreter hands to the runtime: one action per executed instruction that does
something outside the program (motion, I/O, waiting). See ``interpreter.py`` for the protocol.

The I/O actions and the inputs' state are the run's shared vocabulary (:mod:`controller.steps`),
which the motion kernel executes without loading this package; :class:`Motion` is the
interpreter's alone (the service side plans it into a :class:`~controller.steps.SegmentStep`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from controller.planner.requests import MotionRequest
from controller.robot.dynamics import Payload
from controller.steps.io_steps import (N_INPUTS, N_OUTPUTS, InputCondition, IOState, SetOutput, WaitInput,
                                      WaitTime)
from controller.steps.source import SourceRef

__all__ = ["N_INPUTS", "N_OUTPUTS", "Action", "IOState", "InputCondition", "Motion", "SetOutput", "WaitInput",
           "WaitTime"]


@dataclass(frozen=True)
class Motion:
    """Move the robot: hand ``request`` to the planner (SI units, world coordinates).

    The move is finished (for FINE) or blended into the next one (for a zone) by the runtime;
    the interpreter has already moved on. ``request.source`` says where it was written.
    """

    request: MotionRequest
    source: SourceRef
    #: The payload at the flange during the move (the program's last LOAD), for the dynamics;
    #: None when the program has given none (the cabinet's active load applies).
    payload: Payload | None = None
    #: Collision supervision's sensitivity per axis [%] during the move (the program's last
    #: SUPERVISION); None when the program has given none (the cabinet's setting applies).
    supervision: tuple[float, ...] | None = None
    #: SUPERVISION's RETRACT= [m] during the move (0 off); None: the cabinet's setting.
    retract: float | None = None


Action = Union[Motion, SetOutput, WaitTime, WaitInput]
