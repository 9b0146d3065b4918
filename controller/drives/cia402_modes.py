"""The drive's modes of operation other than the CSP fast path, and its stop ramps.

:class:`Motion` holds one drive's profile generator state (reference position ``p``
[increments] and velocity ``v`` [increments/s]) and, at each SYNC, turns the drive's objects into
the reference the axis model follows:

- profile position (1): 0x607A with the new-set-point handshake (controlword bit 4, statusword
  bit 12 set-point acknowledge), change set immediately (bit 5), relative (bit 6; relative to
  the preceding target), one buffered set-point, 0x6081/0x6083/0x6084, target reached (bit 10)
  within 0x6067 for 0x6068 ms;
- profile velocity (3): 0x60FF ramped with 0x6083/0x6084; bit 10 within 0x606D for 0x606E ms,
  bit 12 "speed = 0" within 0x606F for 0x6070 ms;
- homing (6): :mod:`controller.drives.homing`;
- cyclic synchronous velocity (9): 0x60FF + 0x60B1 each SYNC; torque (10): 0x6071 + 0x60B2
  per mille of the rated torque (the axis model integrates the torque);
- stops: halt (bit 8, 0x605D), quick stop (0x605A), shutdown (0x605B), disable operation
  (0x605C) and fault reaction (0x605E) ramps: slow-down ramp (0x6084), quick-stop ramp
  (0x6085) or the torque limit ("current limit"; the model has no voltage limit, so
  "voltage limit" brakes at the torque limit too).
"""

from __future__ import annotations

import math
from collections import deque

from controller.fieldbus import cia402 as sm
from controller.drives.homing import Homing
from controller.drives.profiles import position_step, stopping_step, velocity_step
from controller.drives.switches import Switches

PP, PV, HM, CSP, CSV, CST = 1, 3, 6, 8, 9, 10
SUPPORTED_MODES = (PP, PV, HM, CSP, CSV, CST)
#: [s] profile position's reference filter: a moving average of the generator's position over
#: this time (the "average movement time" drives offer), which turns the trapezoid's steps in
#: acceleration into ramps, so the position loop's integrator does not carry the axis past the
#: target: a 12 deg move at 40 deg/s ends within its 0.01 deg window
PP_FILTER_TIME = 0.04
SUPPORTED_MASK = 0x1 | 0x4 | 0x20 | 0x80 | 0x100 | 0x200    # 0x6502 bits of the modes above

CW_NEW_SET_POINT = 1 << 4     # profile position; homing: start
CW_IMMEDIATELY = 1 << 5
CW_RELATIVE = 1 << 6
CW_HALT = 1 << 8
SW_SET_POINT_ACK = 1 << 12    # profile position
SW_SPEED_ZERO = 1 << 12       # profile velocity
#: the statusword bits whose meaning depends on the mode (10 target reached, 11 internal limit,
#: 12 and 13 the mode's own)
MODE_BITS = sm.SW_TARGET_REACHED | sm.SW_INTERNAL_LIMIT | (1 << 12) | (1 << 13)


class Motion:
    """One drive's profile generator and stop ramp (drive units). Owned by an EmulatedDrive."""

    def __init__(self, node):
        self.node = node
        self.homing = Homing(self)
        self.p = 0.0
        self.v = 0.0
        self.stop_decel: float | None = None   # a stop ramp is running at this deceleration
        self.stop_then: str | None = None      # the state entered once stopped (None: stay)
        self.halted = False
        self.filtered = deque()                # PP: the generator's last positions [increments]
        self.filtered_sum = 0.0
        # the set-points of profile position and the status windows (see clear)
        self.pp_target: float | None = None
        self.pp_buffer: float | None = None
        self.pp_done = True
        self.last_target = 0.0
        self.ack = False
        self.edge = False
        self.in_window_since: float | None = None
        self.zero_since: float | None = None
        self.limited = False                   # the PP target was clipped to a software limit

    def clear(self) -> None:
        """Forget set-points (mode change, power-up)."""
        self.pp_target = None
        self.pp_buffer = None
        self.pp_done = True
        self.last_target = 0.0
        self.ack = False
        self.edge = False
        self.in_window_since = None
        self.zero_since = None
        self.limited = False
        self.homing.stop()

    def take_reference(self) -> None:
        """Start from where the axis model's reference is: no jump at a mode change or stop."""
        node = self.node
        ipr = node.increments_per_rad
        self.p = node.drive_set.axis_reference(node.axis_index) * ipr + node.servo.offset
        self.v = node.drive_set.axis_velocity(node.axis_index) * ipr
        self.filtered.clear()

    # --- controlword ---------------------------------------------------------------------------

    def on_controlword(self, controlword: int, previous: int) -> None:
        """The mode-specific controlword bits (any controlword, SDO or RPDO)."""
        rising = controlword & CW_NEW_SET_POINT and not previous & CW_NEW_SET_POINT
        mode = self.node.servo.mode
        if mode == PP:
            if rising:
                self.edge = True
                self._accept_set_point()
            if not controlword & CW_NEW_SET_POINT:
                self.ack = False
        elif mode == HM:
            if rising and self.node.power.state == sm.OPERATION_ENABLED:
                self.take_reference()
                self.homing.start()
            elif not controlword & CW_NEW_SET_POINT and self.homing.running:
                self.homing.interrupt()
        self.refresh_status()                  # the bits this controlword changed, at once

    # --- stop ramps ----------------------------------------------------------------------------

    def ramp_of(self, option: int) -> float | None:
        """Deceleration [increments/s^2] of a stop option code's ramp; None: no ramp (coast/brake)."""
        node = self.node
        kind = option if option <= 4 else option - 4
        if kind == 1:
            return max(1.0, float(node.read_int(0x6084, 0)))
        if kind == 2:
            return max(1.0, float(node.quick_stop_decel_inc))
        if kind in (3, 4):
            return node.torque_limit_decel
        return None

    def begin_stop(self, deceleration: float, then: str | None) -> None:
        if self.stop_decel is None:
            self.take_reference()
        self.stop_decel = deceleration
        self.stop_then = then

    def end_stop(self) -> None:
        self.stop_decel = None
        self.stop_then = None

    @property
    def stopping(self) -> bool:
        return self.stop_decel is not None

    # --- one SYNC ------------------------------------------------------------------------------

    def demand(self, now: float, substeps: int = 1) -> float:
        """The reference [increments] at the end of this period (the node is powered): the
        profile generators and stop ramps advance ``substeps`` drive cycles of the period."""
        node = self.node
        period = node.period
        if node.servo.mode == CSV and self.stop_decel is None and not node.power.controlword & CW_HALT:
            v = node.read_int(0x60FF, 0) + node.read_int(0x60B1, 0)   # cyclic: one set-point a period
            self.p += 0.5 * (self.v + v) * period
            self.v = float(v)
            return self.p
        dt = period / substeps
        if node.servo.mode != PP or self.stop_decel is not None or self.halted:
            for k in range(substeps):
                self._cycle(now + k * dt, dt)
            self.filtered.clear()
            return self.p
        filtered, length = self.filtered, max(1, round(PP_FILTER_TIME / dt))
        if len(filtered) != length:            # start from rest at the present reference
            filtered.clear()
            filtered.extend([self.p] * length)
            self.filtered_sum = self.p * length
        for k in range(substeps):
            self._cycle(now + k * dt, dt)
            filtered.append(self.p)
            self.filtered_sum += self.p - filtered.popleft()
        if self.pp_done and filtered[0] == self.p and all(x == self.p for x in filtered):
            self.filtered_sum = self.p * len(filtered)    # at rest: no rounding left over
        return self.filtered_sum / len(filtered)

    def _cycle(self, now: float, dt: float) -> None:
        """One drive cycle of the profile generator or stop ramp."""
        node = self.node
        if self.stop_decel is not None:
            self.p, self.v = stopping_step(self.p, self.v, self.stop_decel, dt)
            return
        mode = node.servo.mode
        halt = node.power.controlword & CW_HALT and mode in (PP, PV, HM)
        if halt:
            if not self.halted:
                self.halted = True
                if mode == HM and self.homing.running:
                    self.homing.interrupt()
            decel = self.ramp_of(node.read_int(0x605D, 0)) or node.torque_limit_decel
            self.p, self.v = stopping_step(self.p, self.v, decel, dt)
            return
        self.halted = False
        if mode == PP:
            self._profile_position(dt)
        elif mode == PV:
            limit = node.read_int(0x607F, 0)
            v = self._ramp(self.v, max(-limit, min(limit, node.read_int(0x60FF, 0))), dt)
            self.p += 0.5 * (self.v + v) * dt
            self.v = v
        elif mode == HM:
            self.p, self.v = self.homing.step(self.p, self.v, dt, now)

    def _ramp(self, v: float, target: float, dt: float) -> float:
        node = self.node
        return velocity_step(v, float(target), max(1.0, node.read_int(0x6083, 0)),
                             max(1.0, node.read_int(0x6084, 0)), dt)

    def _accept_set_point(self) -> None:
        """Profile position: take a new set-point (0x607A, bit 4's rising edge) if it can be,
        now or into the buffer; statusword bit 12 acknowledges it, bit 11 says it was clipped
        to a software position limit (0x607D)."""
        node = self.node
        if not (self.edge and not self.ack and node.position_valid
                and node.power.state == sm.OPERATION_ENABLED and node.servo.mode == PP):
            return
        cw = node.power.controlword
        target = float(node.servo.target)
        if cw & CW_RELATIVE:
            target += self.last_target
        lo, hi = node.limit_min, node.limit_max
        clipped = target
        if lo < hi:
            clipped = min(max(target, lo), hi)
        immediate = cw & CW_IMMEDIATELY or self.pp_target is None or self.pp_done
        if immediate:
            self.pp_target, self.pp_buffer, self.pp_done = clipped, None, False
            self.in_window_since = None
        elif self.pp_buffer is None:
            self.pp_buffer = clipped
        else:
            return
        self.ack, self.edge = True, False
        self.last_target = clipped
        self.limited = clipped != target

    def profile_velocity(self) -> float:
        """0x6081 within 0x607F max profile velocity [increments/s]."""
        node = self.node
        return max(1.0, float(min(node.read_int(0x6081, 0), node.read_int(0x607F, 0))))

    def _profile_position(self, dt: float) -> None:
        node = self.node
        self._accept_set_point()
        if self.pp_target is None or self.pp_done:
            self.v = 0.0
            return
        v_max = self.profile_velocity()
        self.p, self.v, done = position_step(self.p, self.v, self.pp_target, v_max,
                                             max(1.0, node.read_int(0x6083, 0)),
                                             max(1.0, node.read_int(0x6084, 0)), dt)
        if done:
            if self.pp_buffer is not None:
                self.pp_target, self.pp_buffer = self.pp_buffer, None
                self.in_window_since = None
            else:
                self.pp_done = True

    def torque_demand(self) -> float:
        """CST: the joint torque [N m] of 0x6071 + 0x60B2, none beyond 0x6080 max motor speed."""
        node = self.node
        limit = node.read_int(0x6072, 0)                       # max torque [per mille]
        permille = max(-limit, min(limit, node.read_int(0x6071, 0) + node.read_int(0x60B2, 0)))
        node.servo.torque_command = permille
        torque = permille / 1000.0 * node.rated_torque * node.gear_ratio
        w = node.drive_set.axis_velocity(node.axis_index)
        max_speed = node.read_int(0x6080, 0) * 2 * math.pi / 60 / node.gear_ratio   # rpm at the motor
        if abs(w) >= max_speed and torque * w > 0:
            return 0.0
        return torque

    # --- statusword --------------------------------------------------------------------------

    def refresh_status(self) -> None:
        """The mode's statusword bits now, not at the next axis step (a mode change, a
        set-point): bits 10-13 recomputed at the drive's present time."""
        node = self.node
        power = node.power
        if power.state != sm.OPERATION_ENABLED or node.drive_set is None:
            return
        mode = node.servo.mode
        if mode == CSP:
            bits = sm.SW_FOLLOWING if node.servo.homed else 0
        else:
            bits = self.status_bits(node.drive_set.cycle.clock.plant_time)
        power.flags = (power.flags & ~MODE_BITS) | bits

    def status_bits(self, now: float) -> int:
        """Bits 10, 12 and 13 of the present mode (OPERATION ENABLED); ``now`` [s] counts SYNC
        periods, so the window times (0x6068, 0x606E, 0x6070) pass with the profile's own time
        however fast the master sends SYNC."""
        node = self.node
        mode = node.servo.mode
        if self.halted:
            return sm.SW_TARGET_REACHED if self.v == 0.0 else 0
        if mode == PP:
            bits = SW_SET_POINT_ACK if self.ack else 0
            if self.limited:
                bits |= sm.SW_INTERNAL_LIMIT
            if self.pp_done and self.pp_target is not None:
                if abs(node.servo.position - self.pp_target) <= node.read_int(0x6067, 0):
                    if self.in_window_since is None:
                        self.in_window_since = now
                    if now - self.in_window_since >= node.read_int(0x6068, 0) / 1000.0 - 1e-9:
                        bits |= sm.SW_TARGET_REACHED
                else:
                    self.in_window_since = None
            elif self.pp_target is None:
                bits |= sm.SW_TARGET_REACHED
            return bits
        if mode == PV:
            bits = 0
            target = node.read_int(0x60FF, 0)
            if abs(node.servo.velocity - target) <= node.read_int(0x606D, 0):
                if self.in_window_since is None:
                    self.in_window_since = now
                if now - self.in_window_since >= node.read_int(0x606E, 0) / 1000.0 - 1e-9:
                    bits |= sm.SW_TARGET_REACHED
            else:
                self.in_window_since = None
            if abs(node.servo.velocity) <= node.read_int(0x606F, 0):
                if self.zero_since is None:
                    self.zero_since = now
                if now - self.zero_since >= node.read_int(0x6070, 0) / 1000.0 - 1e-9:
                    bits |= SW_SPEED_ZERO
            else:
                self.zero_since = None
            return bits
        if mode == HM:
            return self.homing.status_bits()
        if mode in (CSV, CST):
            return sm.SW_FOLLOWING
        return 0


def option_allowed(index: int, value: int) -> bool:
    """Option codes this drive implements: 0x605A 0-8, 0x605B/0x605C 0-1, 0x605D 1-4, 0x605E 0-4."""
    return value in {0x605A: range(0, 9), 0x605B: range(0, 2), 0x605C: range(0, 2),
                     0x605D: range(1, 5), 0x605E: range(0, 5)}[index]


def drive_mechanics(joint, scaling, params, switches: Switches) -> dict:
    """The keyword arguments of :class:`EmulatedDrive` that come from a joint's mechanics."""
    ipr = scaling.increments_per_rad
    return dict(switches=switches, travel=(joint.lower, joint.upper),
                rated_torque=joint.drive.rated_torque, gear_ratio=joint.gear_ratio,
                torque_limit_decel=params.peak_torque * params.gear_ratio / params.inertia * ipr)


def profile_defaults(joint, scaling) -> dict:
    """Factory values of the profile, homing and stop objects, from the joint's limits."""
    ipr = scaling.increments_per_rad
    v, a = joint.max_velocity * ipr, joint.max_acceleration * ipr
    return {
        (0x6081, 0): round(0.5 * v), (0x6083, 0): round(a), (0x6084, 0): round(a),
        (0x6067, 0): round(math.radians(0.01) * ipr), (0x6068, 0): 10,
        (0x606D, 0): round(math.radians(0.5) * ipr), (0x606E, 0): 10,
        (0x606F, 0): round(math.radians(0.1) * ipr), (0x6070, 0): 10,
        (0x6099, 1): round(0.1 * v), (0x6099, 2): round(0.02 * v), (0x609A, 0): round(a),
        (0x6080, 0): round(joint.max_velocity * joint.gear_ratio * 60 / (2 * math.pi)),
        (0x607F, 0): round(v),                                         # max profile velocity
        (0x6072, 0): round(1000.0 * joint.drive.peak_torque / joint.drive.rated_torque),   # max torque
    }
