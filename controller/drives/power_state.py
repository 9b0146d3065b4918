"""The drive's CiA 402 power state machine: its state, the controlword it walks on, the statusword.

One part of an :class:`~controller.drives.emulated_drive.EmulatedDrive` (as canopen's
``LocalNode`` has its ``nmt`` and ``emcy``). A controlword from SDO or RPDO walks the state
machine of :mod:`controller.fieldbus.cia402`; entering OPERATION ENABLED takes the axis's present
reference (no jump), leaving it applies the stop option codes 0x605A-0x605C, each a ramp of the
drive's :class:`~controller.drives.cia402_modes.Motion` or an immediate disable.
"""

from __future__ import annotations

from controller.fieldbus import cia402 as sm

_ENABLED, _FAULT_REACTION = sm.OPERATION_ENABLED, sm.FAULT_REACTION_ACTIVE
_CSP = 8


class PowerStateMachine:
    """State, controlword and the statusword's state and monitoring bits of one drive.

    ``flags`` holds the statusword bits the drive's monitoring sets each period (target
    reached, internal limit, following, following error, the mode's bits 12/13);
    ``brake_status`` is bit 14 (holding brake released).
    """

    def __init__(self, node):
        self.node = node
        self.state = sm.SWITCH_ON_DISABLED
        self.controlword = 0
        self.flags = 0
        self.brake_status = 0              # sm.SW_BRAKE_OPEN while the holding brake is released
        #: (state, controlword, quick stop option) that the controlword, repeated, left as it was
        self._steady: tuple | None = None

    def reset(self) -> None:
        """Power-up: SWITCH ON DISABLED, no controlword, no status bits."""
        self.set_state(sm.SWITCH_ON_DISABLED)
        self.controlword = 0
        self.flags = 0
        self.brake_status = 0

    @property
    def statusword(self) -> int:
        return sm.state_bits(self.state) | sm.SW_REMOTE | self.flags | self.brake_status

    def set_state(self, new: str) -> None:
        """Change the CiA 402 state (a plain attribute for the SYNC path; changes go through
        here so that an observer hears of each)."""
        old, self.state = self.state, new
        node = self.node
        if old != new and node.observer is not None:
            node.observer(node, "state", old, new)

    @property
    def powered(self) -> bool:
        """The power stage is on: enabled, quick-stopping, or braking on a fault-reaction ramp."""
        state = self.state
        return (state == _ENABLED or state == sm.QUICK_STOP_ACTIVE
                or (state == _FAULT_REACTION and self.node.motion.stop_decel is not None))

    def apply_controlword(self, controlword: int, now: float) -> None:
        """0x6040 from SDO or RPDO: walk the state machine, start stop ramps, pass the mode's bits on."""
        node = self.node
        previous, self.controlword = self.controlword, controlword
        motion, servo = node.motion, node.servo
        steady = (self.state, controlword, node.quick_stop_option)
        if previous == controlword and steady == self._steady and servo.mode == _CSP:
            return          # the same controlword again in the same state: nothing to walk
        new, transition = sm.next_state(self.state, controlword, previous, node.quick_stop_option)
        if transition is None:
            # (next_state is a function of its arguments: the same ones lead nowhere again)
            self._steady = steady if previous == controlword else None
            if servo.mode != _CSP:
                motion.on_controlword(controlword, previous)
            return
        self._steady = None
        if transition == 15:
            node.errors.clear()
            self.flags = 0
            servo.blocked = False
        if new == sm.OPERATION_ENABLED:
            if self.state != sm.QUICK_STOP_ACTIVE:
                node.drive_set.hold_axis(node.axis_index)
            motion.end_stop()
            motion.clear()
            motion.take_reference()
            if servo.mode == _CSP:
                servo.target = round(motion.p)
            servo.fe_since = None
            node.watchdogs.syncs_without_rpdo = 0
        elif self.state == sm.OPERATION_ENABLED and transition in (5, 8, 11):
            option = {5: node.read_int(0x605C, 0), 8: node.read_int(0x605B, 0),
                      11: node.quick_stop_option}[transition]
            ramp = motion.ramp_of(option) if transition == 11 or option == 1 else None
            if ramp is None:                       # option 0: disable the drive function now
                new = sm.SWITCH_ON_DISABLED if transition == 11 else new
            elif transition == 11:
                motion.begin_stop(ramp, sm.SWITCH_ON_DISABLED if option <= 4 else None)
            else:                                  # stay enabled while the slow-down ramp runs
                motion.begin_stop(ramp, new)
                return
        else:
            motion.end_stop()
        self.set_state(new)
        motion.on_controlword(controlword, previous)
