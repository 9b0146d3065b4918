"""What the master hands back each cycle: feedback, alarms, bus statistics.

All arrays have shape (6,), one entry per axis (node 1..6), SI units.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from controller.fieldbus.cia402 import FAULT, FAULT_REACTION_ACTIVE, OPERATION_ENABLED, SW_BRAKE_OPEN
from controller.fieldbus.emcy import (DRIVE_LEFT_ENABLED, EMCY_MEANINGS, FOREIGN_SDO_WRITE,  # noqa: F401 (the master's API)
                                      PDO_MAPPING_CHANGED, emcy_meaning)

@dataclass(frozen=True)
class Alarm:
    """One alarm of one axis.

    ``source`` is ``"emcy"`` (an EMCY frame from the drive) or ``"master"`` (found by the
    master: heartbeat loss, missing TPDOs). ``time`` is bus time [s] (simulated in lockstep).
    """

    axis: int
    code: int
    meaning: str
    time: float
    source: str = "emcy"
    register: int = 0
    data: bytes = b""

    def __str__(self) -> str:
        return f"axis {self.axis}: 0x{self.code:04X} {self.meaning} ({self.source}, t={self.time:.4f} s)"


@dataclass(frozen=True)
class Feedback:
    """The drives' answer to one SYNC.

    Attributes
    ----------
    time : float
        Bus time [s] at the end of the cycle (simulated in lockstep, since start in realtime).
    cycle : int
        Cycle number (0 for the first SYNC).
    target : ndarray (6,)
        Joint targets sent with this SYNC [rad] (the held actual position for axes not enabled).
    position, velocity : ndarray (6,)
        Actual joint position [rad] and velocity [rad/s] (0x6064, 0x606C).
    torque : ndarray (6,)
        Actual motor torque [N m] (0x6077 per mille of the rated torque).
    current : ndarray (6,) or None
        Actual motor current as a share of the rated current (0x6078 / 1000).
    following_error : ndarray (6,)
        ``target - position`` [rad].
    statusword : tuple of int, length 6
    state : tuple of str, length 6
        CiA 402 state names (``"OPERATION ENABLED"``...), see :mod:`controller.fieldbus.cia402`.
    fresh : ndarray of bool (6,)
        True where the drive's TPDOs for this SYNC arrived; False: values are from an
        earlier cycle (frame lost, node silent).
    late : bool
        Realtime only: the cycle started more than the tolerance after its deadline.
    """

    time: float
    cycle: int
    target: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    torque: np.ndarray
    following_error: np.ndarray
    statusword: tuple[int, ...]
    state: tuple[str, ...]
    fresh: np.ndarray
    late: bool = False
    current: np.ndarray | None = None

    @cached_property
    def enabled(self) -> bool:
        """Every axis is in OPERATION ENABLED (asked several times a cycle: worked out once)."""
        return self.state.count(OPERATION_ENABLED) == len(self.state)

    @property
    def brake_open(self) -> tuple[bool, ...]:
        """Per axis: the drive reports its holding brake released (statusword bit 14, the
        emulated drive's manufacturer-specific bit; see docs/object-dictionary.md)."""
        return tuple(bool(s & SW_BRAKE_OPEN) for s in self.statusword)

    @property
    def faulted_axes(self) -> tuple[int, ...]:
        """1-based axes in FAULT or FAULT REACTION ACTIVE."""
        state = self.state
        if FAULT not in state and FAULT_REACTION_ACTIVE not in state:
            return ()                    # (every cycle: the common answer without a loop)
        return tuple(i + 1 for i, s in enumerate(state) if s.startswith("FAULT"))


@dataclass
class BusStatistics:
    """Counters of the cyclic exchange (a snapshot: :meth:`CanopenMaster.statistics`).

    ``load`` is the bus load of the last cycle (0..1, nominal frame lengths),
    ``load_worst`` the same with worst-case bit stuffing; ``jitter_*`` are realtime start
    jitters [s] (cycle start minus deadline), zero in lockstep.
    """

    cycles: int = 0
    frames_tx: int = 0
    frames_rx: int = 0
    bits: int = 0
    load: float = 0.0
    load_worst: float = 0.0
    late_cycles: int = 0
    overruns: int = 0
    missing_tpdos: int = 0
    jitter_p50: float = 0.0
    jitter_p99: float = 0.0
    jitter_max: float = 0.0
    frames_per_s: float = 0.0
    warnings: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, list) else v) for k, v in self.__dict__.items()}
