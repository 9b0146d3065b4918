"""The CiA 402 power state machine: states, statusword patterns, controlword commands.

Pure functions shared by the emulated drive (which walks the machine on each controlword) and
the master (which decodes statuswords and picks the controlword leading to a wanted state).
State names are those of CiA 402 and of ``canopen.profiles.p402`` (upper case, spaces).
"""

from __future__ import annotations

import functools
import operator

from canopen.profiles.p402 import State402

# The states and their statusword coding come from canopen's CiA 402 tables (State402), so the
# master, the emulated drives and canopen's BaseNode402 agree by construction.
NOT_READY_TO_SWITCH_ON = "NOT READY TO SWITCH ON"
SWITCH_ON_DISABLED = "SWITCH ON DISABLED"
READY_TO_SWITCH_ON = "READY TO SWITCH ON"
SWITCHED_ON = "SWITCHED ON"
OPERATION_ENABLED = "OPERATION ENABLED"
QUICK_STOP_ACTIVE = "QUICK STOP ACTIVE"
FAULT_REACTION_ACTIVE = "FAULT REACTION ACTIVE"
FAULT = "FAULT"

STATES = tuple(State402.SW_MASK)
assert set(STATES) == {NOT_READY_TO_SWITCH_ON, SWITCH_ON_DISABLED, READY_TO_SWITCH_ON, SWITCHED_ON,
                       OPERATION_ENABLED, QUICK_STOP_ACTIVE, FAULT_REACTION_ACTIVE, FAULT}

# Statusword bits 0-3, 5, 6 per state, and the (mask, value, state) triples that decode them.
_STATE_BITS = {state: value for state, (_, value) in State402.SW_MASK.items()}
_DECODE = tuple((mask, value, state) for state, (mask, value) in State402.SW_MASK.items())
_STATE_MASK = functools.reduce(operator.or_, (mask for mask, _, _ in _DECODE))   # the state bits

# Other statusword bits.
SW_VOLTAGE_ENABLED = 1 << 4
SW_QUICK_STOP = 1 << 5          # 1 = quick stop NOT active
SW_WARNING = 1 << 7
SW_REMOTE = 1 << 9
SW_TARGET_REACHED = 1 << 10
SW_INTERNAL_LIMIT = 1 << 11     # torque saturation or software position limit active
SW_FOLLOWING = 1 << 12          # CSP: drive follows the command value
SW_FOLLOWING_ERROR = 1 << 13    # CSP: following error beyond the window for the time-out
# Bits 14 and 15 are the manufacturer's (CiA 402); this drive reports its holding brake in 14.
SW_BRAKE_OPEN = 1 << 14         # the holding brake is released (0: closed, engaged)

# Controlword commands (the bits the master writes) and bit 7 (fault reset, on its 0 -> 1 edge).
CW_SHUTDOWN = State402.CW_SHUTDOWN                    # 0x0006
CW_SWITCH_ON = State402.CW_SWITCH_ON                  # 0x0007
CW_ENABLE_OPERATION = State402.CW_OPERATION_ENABLED   # 0x000F
CW_DISABLE_VOLTAGE = State402.CW_DISABLE_VOLTAGE      # 0x0000
CW_QUICK_STOP = State402.CW_QUICK_STOP                # 0x0002
CW_DISABLE_OPERATION = State402.CW_SWITCH_ON          # 0x0007 (the same pattern as switch on)
CW_FAULT_RESET = State402.CW_SWITCH_ON_DISABLED       # 0x0080 (bit 7: fault reset on its rising edge)


def _decode_by_table(statusword: int) -> str:
    for mask, value, state in _DECODE:
        if statusword & mask == value:
            return state
    return NOT_READY_TO_SWITCH_ON  # unreachable: the table covers every bit pattern


# Every pattern of the state bits, decoded once: master and drives decode a dozen statuswords a
# cycle, and canopen's table is walked in its own order (the first match wins) only here.
_DECODED = tuple(_decode_by_table(bits) for bits in range(_STATE_MASK + 1))
_POWERED_STATES = (READY_TO_SWITCH_ON, SWITCHED_ON, OPERATION_ENABLED, QUICK_STOP_ACTIVE, FAULT_REACTION_ACTIVE)
_STATE_BITS_WITH_VOLTAGE = {state: bits | (SW_VOLTAGE_ENABLED if state in _POWERED_STATES else 0)
                            for state, bits in _STATE_BITS.items()}


def decode_state(statusword: int) -> str:
    """The CiA 402 state a statusword reports (``"NOT READY TO SWITCH ON"`` ... ``"FAULT"``)."""
    return _DECODED[statusword & _STATE_MASK]


def state_bits(state: str) -> int:
    """Statusword bits 0-3, 5 and 6 of a state, plus bit 4 (voltage) where power is on."""
    return _STATE_BITS_WITH_VOLTAGE[state]


def command_of(controlword: int) -> str:
    """The device-control command a controlword encodes (bit 7 aside).

    One of ``"disable voltage"``, ``"quick stop"``, ``"shutdown"``, ``"switch on"``,
    ``"enable operation"`` (CiA 402 table "device control commands"; ``switch on`` and
    ``disable operation`` share a pattern).
    """
    if controlword & 0x02 == 0:
        return "disable voltage"
    if controlword & 0x06 == 0x02:
        return "quick stop"
    if controlword & 0x07 == 0x06:
        return "shutdown"
    if controlword & 0x0F == 0x07:
        return "switch on"
    return "enable operation"


@functools.lru_cache(maxsize=4096)   # pure: six drives ask it every SYNC, mostly the same question
def next_state(state: str, controlword: int, previous_controlword: int,
               quick_stop_option: int = 2) -> tuple[str, int | None]:
    """One step of the state machine on a controlword.

    Parameters
    ----------
    state : str
        The present state.
    controlword, previous_controlword : int
        The new controlword and the one before it (for the fault-reset edge of bit 7).
    quick_stop_option : int
        Object 0x605A: 1-4 (2 default) end in SWITCH ON DISABLED once stopped, 5-8 stay in
        QUICK STOP ACTIVE (and may go back to OPERATION ENABLED, transition 16); the ramp
        itself is the drive's business.

    Returns
    -------
    (state, transition) : tuple of str and int or None
        The state the command leads to and the CiA 402 transition number taken (None if
        the command does not change the state). FAULT REACTION ACTIVE and the end of a quick
        stop ramp are left by the drive itself, not by a controlword.
    """
    if state == FAULT:
        if controlword & CW_FAULT_RESET and not previous_controlword & CW_FAULT_RESET:
            return SWITCH_ON_DISABLED, 15
        return FAULT, None
    if state in (FAULT_REACTION_ACTIVE, NOT_READY_TO_SWITCH_ON):
        return state, None
    command = command_of(controlword)
    if state == SWITCH_ON_DISABLED:
        if command in ("shutdown",):
            return READY_TO_SWITCH_ON, 2
        return state, None
    if state == READY_TO_SWITCH_ON:
        if command == "switch on":
            return SWITCHED_ON, 3
        if command == "enable operation":  # 3 then 4 in one go, as drives commonly allow
            return OPERATION_ENABLED, 4
        if command in ("disable voltage", "quick stop"):
            return SWITCH_ON_DISABLED, 7
        return state, None
    if state == SWITCHED_ON:
        if command == "enable operation":
            return OPERATION_ENABLED, 4
        if command == "shutdown":
            return READY_TO_SWITCH_ON, 6
        if command in ("disable voltage", "quick stop"):
            return SWITCH_ON_DISABLED, 10
        return state, None
    if state == OPERATION_ENABLED:
        if command == "switch on":  # disable operation
            return SWITCHED_ON, 5
        if command == "shutdown":
            return READY_TO_SWITCH_ON, 8
        if command == "disable voltage":
            return SWITCH_ON_DISABLED, 9
        if command == "quick stop":
            return QUICK_STOP_ACTIVE, 11
        return state, None
    if state == QUICK_STOP_ACTIVE:
        if command == "disable voltage":
            return SWITCH_ON_DISABLED, 12
        if command == "enable operation" and quick_stop_option in (5, 6, 7, 8):
            return OPERATION_ENABLED, 16
        return state, None
    raise ValueError(f"unknown CiA 402 state {state!r}; expected one of {', '.join(STATES)}")


def controlword_towards(state: str, wanted: str) -> int:
    """The controlword a master sends from ``state`` to move one step towards ``wanted``.

    ``wanted`` is OPERATION ENABLED, SWITCHED ON, READY TO SWITCH ON or SWITCH ON DISABLED.
    A FAULT is left only by :data:`CW_FAULT_RESET` edges, which the master sends on purpose,
    so from FAULT this returns the controlword with bit 7 low (the edge's first half).
    """
    if wanted == SWITCH_ON_DISABLED:
        return CW_DISABLE_VOLTAGE
    if state == FAULT:
        return CW_DISABLE_VOLTAGE
    if wanted == READY_TO_SWITCH_ON:
        return CW_SHUTDOWN
    if wanted == SWITCHED_ON:
        return CW_SWITCH_ON if state in (READY_TO_SWITCH_ON, OPERATION_ENABLED, SWITCHED_ON) else CW_SHUTDOWN
    if wanted == OPERATION_ENABLED:
        if state in (SWITCHED_ON, OPERATION_ENABLED, READY_TO_SWITCH_ON):
            return CW_ENABLE_OPERATION if state != READY_TO_SWITCH_ON else CW_SWITCH_ON
        if state == QUICK_STOP_ACTIVE:
            return CW_DISABLE_VOLTAGE
        return CW_SHUTDOWN
    raise ValueError(f"cannot steer towards {wanted!r}; expected OPERATION ENABLED, SWITCHED ON, "
                     "READY TO SWITCH ON or SWITCH ON DISABLED")
