"""What the master hands back each cycle: feedback, alarms, bus statistics.

All arrays have shape (6,), one entry per axis (node 1..6), SI units.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from controller.bus.cia402 import FAULT, FAULT_REACTION_ACTIVE, OPERATION_ENABLED, SW_BRAKE_OPEN

# EMCY error codes the emulated drives send and the master raises itself (CiA 301 / CiA 402).
EMCY_MEANINGS = {
    0x0000: "error reset / no error",
    0x1000: "generic error",
    0x2310: "continuous over-current",
    0x2320: "short circuit at the motor side",
    0x7305: "incremental encoder 1 fault",
    0x8130: "heartbeat lost (life guard / heartbeat error)",
    0x8250: "RPDO time-out (no target received for too many periods)",
    0x8611: "following error too large",
    0x8612: "software position limit reached",
    0x8700: "SYNC lost (no SYNC for too many periods)",
    0xFF10: "holding brake does not hold (the axis moved with the brake closed)",
    # found by the master itself (device-specific range)
    0xFF20: "drive left OPERATION ENABLED without the master asking",
    0xFF21: "PDO mapping differs from the one the master configured",
    0xFF22: "SDO write to the drive by another node",
}
DRIVE_LEFT_ENABLED = 0xFF20
PDO_MAPPING_CHANGED = 0xFF21
FOREIGN_SDO_WRITE = 0xFF22
_CLASSES = (  # (mask, code, meaning) for codes not listed above
    (0xFF00, 0x1000, "generic error"),
    (0xF000, 0x2000, "current"),
    (0xF000, 0x3000, "voltage"),
    (0xF000, 0x4000, "temperature"),
    (0xFF00, 0x5000, "device hardware"),
    (0xF000, 0x6000, "device software"),
    (0xFF00, 0x7000, "additional modules"),
    (0xF000, 0x8000, "monitoring"),
    (0xFF00, 0x9000, "external error"),
    (0xFF00, 0xF000, "additional functions"),
    (0xFF00, 0xFF00, "device specific"),
)


def emcy_meaning(code: int) -> str:
    """A readable meaning of an EMCY error code (exact where known, else its class)."""
    if code in EMCY_MEANINGS:
        return EMCY_MEANINGS[code]
    for mask, value, meaning in _CLASSES:
        if code & mask == value:
            return meaning
    return "unknown error"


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
        CiA 402 state names (``"OPERATION ENABLED"``...), see :mod:`controller.bus.cia402`.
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
