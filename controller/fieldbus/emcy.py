"""EMCY error codes and their meanings: what the drives send and the master reads (CiA 301 / CiA 402).

The device-specific codes 0xFF20-0xFF25 are the master's own findings, raised as alarms of the
same kind so that one table names every code either side of the bus produces.
"""

from __future__ import annotations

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
    0xFF23: "NMT state changed by another node",
    0xFF24: "axis did not slow down as commanded in a stop: power removed",
    0xFF25: "cyclic feedback (the TPDOs answering SYNC) missing: power removed",
}
DRIVE_LEFT_ENABLED = 0xFF20
PDO_MAPPING_CHANGED = 0xFF21
FOREIGN_SDO_WRITE = 0xFF22
FOREIGN_NMT = 0xFF23
STOP_NOT_SLOWING = 0xFF24
FEEDBACK_LOST = 0xFF25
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
