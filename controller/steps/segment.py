"""A planned segment of a program run: joint samples on the period's grid, as the kernel runs them.

The service side plans a batch of motions into one :class:`SegmentStep`; the motion kernel
executes it by time-scaling (``controller.runtime.kernel.executor``), which it keeps apart:
the step itself is plain, picklable data that crosses the pipe to the kernel's process.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller.robot.dynamics import Payload


@dataclass
class SegmentStep:
    """A planned trajectory as the kernel executes it (picklable: plain arrays).

    ``t`` (N,) s, ``q`` (N, 6) rad, ``lines`` (N,) program line per sample, in the program file
    ``files[file_index[i]]`` (a CALLed program's lines are its own); ``rate``/``accel``
    bound the time-scale ramp; ``caps`` is the largest time-scale (normal, reduced speed);
    ``approach``: a return to the path (after a stop off it), not a program motion.
    """

    t: np.ndarray
    q: np.ndarray
    lines: np.ndarray
    rate: float
    accel: float
    caps: tuple[float, float]
    approach: bool = False
    payload: Payload | None = None    # the program's LOAD during the segment (None: the active load)
    #: the program's SUPERVISION during the segment: six collision sensitivities [%], or None
    supervision: tuple[float, ...] | None = None
    #: the TOOL (flange2tcp, (M, 4, 4)) of each of the segment's M moves and the move of each
    #: sample (N,): where an obstacle meets the arm (None: the robot file's tool)
    tools: np.ndarray | None = None
    tool_index: np.ndarray | None = None
    #: the program files the samples' lines are in (distinct, as the interpreter names them)
    #: and the file of each sample (N,) (None: the files are unknown, "")
    files: tuple[str, ...] = ()
    file_index: np.ndarray | None = None
    #: the program's retract after a collision stop [m] (``SUPERVISION ... RETRACT=``; 0 off),
    #: or None (the cabinet's setting)
    retract: float | None = None

    def file_at(self, i: int) -> str:
        """The program file of sample ``i``'s line ("" when unknown)."""
        if self.file_index is None or not len(self.file_index):
            return ""
        return self.files[int(self.file_index[min(i, len(self.file_index) - 1)])]
