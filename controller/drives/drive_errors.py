"""The drive's error handling: error code 0x603F, error register 0x1001, history 0x1003, EMCY, fault reaction.

One part of an :class:`~controller.drives.emulated_drive.EmulatedDrive`. A fault records its code
(newest first in the pre-defined error field 0x1003), sets the error register, enters FAULT
REACTION ACTIVE, brakes on the fault reaction ramp 0x605E where the axis can (not without an
encoder) and sends the EMCY (CiA 301: code, register, here the statusword as manufacturer data).
"""

from __future__ import annotations

import struct

from canopen.sdo import SdoAbortedError

from controller.fieldbus import cia402 as sm
from controller.fieldbus.emcy import emcy_meaning

ERROR_HISTORY = 8   # sub-indices of 0x1003
ABORT_VALUE_RANGE = 0x06090030
_ERROR_REGISTER = {0x2: 0x03, 0x7: 0x81, 0x8: 0x11}  # by the code's first hex digit: generic + class bit
LIFE_GUARD_ERROR = 0x8130
NO_ENCODER = 0x7305   # encoder fault: no ramp without a position


class DriveErrors:
    """Error code, register and history of one drive, and its fault reaction."""

    def __init__(self, node):
        self.node = node
        self.code = 0
        self.register = 0
        self.history: list[int] = []

    def reset(self) -> None:
        """Power-up: no error, empty history."""
        self.code = 0
        self.register = 0
        self.history = []

    def clear(self) -> None:
        """Fault reset (transition 15): the error is gone; EMCY "error reset" (the history stays)."""
        self.code = 0
        self.register = 0
        self.node.emcy.reset()

    def fault(self, code: int, now: float) -> None:
        """Fault reaction (0x605E): EMCY, error code and register; option 0 closes the brake at
        once, 1-4 brake on a ramp first. The state reads FAULT once the axis stands."""
        node = self.node
        power = node.power
        if power.state in (sm.FAULT, sm.FAULT_REACTION_ACTIVE):
            return
        self.code = code
        self.register = _ERROR_REGISTER.get(code >> 12, 0x01)
        self.history = [code] + self.history[:ERROR_HISTORY - 1]
        powered = power.powered
        power.set_state(sm.FAULT_REACTION_ACTIVE)
        option = node.read_int(0x605E, 0)
        motion = node.motion
        ramp = motion.ramp_of(option) if option else None
        if powered and ramp is not None and code != NO_ENCODER:
            motion.begin_stop(ramp, sm.FAULT)
        else:
            motion.end_stop()
        node.emcy.send(code, self.register, struct.pack("<H", power.statusword))

    def life_guard_lost(self, now: float) -> None:
        """Life guarding event: an enabled drive faults (0x8130, its fault reaction applies);
        otherwise it only reports the EMCY."""
        node = self.node
        if node.power.powered:
            self.fault(LIFE_GUARD_ERROR, now)
        else:
            node.emcy.send(LIFE_GUARD_ERROR, self.register | 0x11, struct.pack("<H", node.power.statusword))

    # --- 0x1003 ------------------------------------------------------------------------------

    def read_history(self, subindex: int) -> int:
        """0x1003 pre-defined error field, newest first; sub 0 the number of errors."""
        if subindex == 0:
            return len(self.history)
        return self.history[subindex - 1] if subindex <= len(self.history) else 0

    def write_history(self, subindex: int, value) -> None:
        """CiA 301: only 0 may be written, to sub 0: it clears the history."""
        if subindex != 0 or value != 0:
            raise SdoAbortedError(ABORT_VALUE_RANGE)
        self.history = []

    def describe(self) -> str:
        return f"0x{self.code:04X} {emcy_meaning(self.code)}"
