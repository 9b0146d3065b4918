"""The vocabulary of a program run that the planning side and the executing side share.

The interpreter and the planner (the cabinet's service side) produce these; the motion kernel
executes them, in a process that never loads ``controller.language``, ``controller.planner``
or ``controller.teach``: where in the program (:class:`SourceRef`), a planned segment
(:class:`SegmentStep`), the I/O steps between segments (:class:`SetOutput`, :class:`WaitTime`,
:class:`WaitInput` with its :class:`InputCondition`) and the inputs' state the program sees
(:class:`IOState`). Depends on ``robot`` (the payload) only.
"""

from controller.steps.io_steps import N_INPUTS, N_OUTPUTS, InputCondition, IOState, SetOutput, WaitInput, WaitTime
from controller.steps.segment import SegmentStep
from controller.steps.source import SourceRef

__all__ = ["N_INPUTS", "N_OUTPUTS", "IOState", "InputCondition", "SegmentStep", "SetOutput", "SourceRef",
           "WaitInput", "WaitTime"]
