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
LIFE_GUARD_ERROR = 0x8130
NO_ENCODER = 0x7305   # encoder fault: no ramp without a position
# 0x1001 bits (CiA 301): generic, current, voltage, temperature, communication, device profile,
# manufacturer-specific
GENERIC, CURRENT, VOLTAGE, TEMPERATURE, COMMUNICATION, PROFILE, MANUFACTURER = 0x01, 0x02, 0x04, 0x08, 0x10, 0x20, 0x80
#: 0x6007 abort connection option codes and 0x1029:1 error behaviour values
NO_ACTION, FAULT_SIGNAL, DISABLE_VOLTAGE, QUICK_STOP = 0, 1, 2, 3
TO_PRE_OPERATIONAL, NO_STATE_CHANGE, TO_STOPPED = 0, 1, 2


def error_register(code: int) -> int:
    """0x1001 of an EMCY error code: the generic bit and the bit of its class (CiA 301 codes:
    2xxx current, 3xxx voltage, 4xxx temperature, 81xx/82xx and the SYNC controller 87xx
    communication, CiA 402's 86xx positioning errors the device profile; additional modules
    7xxx and the device-specific FFxx the manufacturer's)."""
    head = code >> 12
    if head == 0x2:
        return GENERIC | CURRENT
    if head == 0x3:
        return GENERIC | VOLTAGE
    if head == 0x4:
        return GENERIC | TEMPERATURE
    if code >> 8 in (0x81, 0x82, 0x87):
        return GENERIC | COMMUNICATION
    if code >> 8 == 0x86:
        return GENERIC | PROFILE
    if head in (0x7, 0xF):
        return GENERIC | MANUFACTURER
    return GENERIC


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
        once (FAULT before the EMCY leaves), 1-4 brake on a ramp first (FAULT once the axis
        stands)."""
        node = self.node
        power = node.power
        if power.state in (sm.FAULT, sm.FAULT_REACTION_ACTIVE):
            return
        self.code = code
        self.register = error_register(code)
        self.history = [code] + self.history[:ERROR_HISTORY - 1]
        powered = power.powered
        power.set_state(sm.FAULT_REACTION_ACTIVE)
        option = node.read_int(0x605E, 0)
        motion = node.motion
        ramp = motion.ramp_of(option) if option else None
        if powered and ramp is not None and code != NO_ENCODER:
            motion.begin_stop(ramp, sm.FAULT)
        else:
            # nothing to brake on a ramp: the reaction is done within this drive cycle, so a
            # master that resets on the EMCY finds the drive in FAULT (a reset in FAULT
            # REACTION ACTIVE is ignored, as CiA 402 has it)
            motion.end_stop()
            power.set_state(sm.FAULT)
        self.send_emcy(code, self.register)

    def send_emcy(self, code: int, register: int) -> None:
        """An EMCY with the statusword as manufacturer data, unless 0x1014 disables EMCY."""
        node = self.node
        if node.read_int(0x1014, 0) & 0x80000000:
            return
        node.emcy.send(code, register, struct.pack("<H", node.power.statusword))

    def communication_error(self, now: float) -> None:
        """Life guarding or a consumed heartbeat lost (0x8130): an enabled drive reacts as
        0x6007 says (fault, disable voltage, quick stop, nothing), then NMT as 0x1029:1 says
        (pre-operational, no change, stopped); the EMCY goes out in any case."""
        node = self.node
        option = node.read_int(0x6007, 0)
        if node.power.powered and option == FAULT_SIGNAL:
            self.fault(LIFE_GUARD_ERROR, now)
        else:
            if node.power.powered and option in (DISABLE_VOLTAGE, QUICK_STOP):
                node.power.apply_controlword(sm.CW_DISABLE_VOLTAGE if option == DISABLE_VOLTAGE
                                             else sm.CW_QUICK_STOP, now)
            self.send_emcy(LIFE_GUARD_ERROR, self.register | GENERIC | COMMUNICATION)
        behaviour = node.read_int(0x1029, 1)
        if node.nmt_state == 5 and behaviour == TO_PRE_OPERATIONAL:
            node.enter_nmt(127)
        elif behaviour == TO_STOPPED:
            node.enter_nmt(4)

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
