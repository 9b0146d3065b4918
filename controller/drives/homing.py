"""Homing mode (0x6060 = 6): find the home position on a switch, a limit switch or where it is.

Supported methods (0x6098), CiA 402 numbering:

- 1 / 2: negative / positive limit switch and index pulse; 17 / 18 the same without index
  pulse (home at the switch edge);
- 3, 4 / 5, 6: positive / negative home switch and index pulse; 19, 20 / 21, 22 the same
  without index pulse;
- 35 and 37: the current position is the home position.

A switch search runs at 0x6099:1 (speed during search for switch) towards the switch, the
final approach at 0x6099:2 (speed during search for zero) in the method's direction until the
switch changes state; the edge is latched at the switch position (as a hardware capture
would), or the next index pulse (one per motor revolution, at whole multiples of 0x608F:1
absolute increments) beyond it. The drive then moves back onto that home position with
0x6099:2 and 0x609A and, once the axis stands there within the position window 0x6067, sets
the position to the home offset 0x607C (homing attained): from then ``0x6064 = 0x607C`` at home. A method whose switch the joint does not have, or a search that
runs past the joint's travel (its limits plus :data:`TRAVEL_MARGIN`), ends in homing error.

Statusword bits 13, 12, 10 (CiA 402): 0 0 0 in progress, 0 0 1 interrupted or not started,
0 1 0 attained, 0 1 1 attained and stopped, 1 0 x error (x: velocity is zero).
"""

from __future__ import annotations

import math

from controller.fieldbus import cia402 as sm
from controller.drives.profiles import position_step, stopping_step, velocity_step

TRAVEL_MARGIN = math.radians(2.0)
SW_HOMING_ATTAINED = 1 << 12
SW_HOMING_ERROR = 1 << 13
# method -> (switch, direction of the final approach, switch state that ends it, index pulse)
SWITCH_METHODS = {
    1: ("negative_limit", +1, False, True), 2: ("positive_limit", -1, False, True),
    3: ("home", -1, False, True), 4: ("home", +1, True, True),
    5: ("home", +1, False, True), 6: ("home", -1, True, True),
    17: ("negative_limit", +1, False, False), 18: ("positive_limit", -1, False, False),
    19: ("home", -1, False, False), 20: ("home", +1, True, False),
    21: ("home", +1, False, False), 22: ("home", -1, True, False),
}
CURRENT_POSITION_METHODS = (35, 37)
METHODS = tuple(sorted(SWITCH_METHODS)) + CURRENT_POSITION_METHODS


class Homing:
    """One drive's homing procedure; stepped by :class:`~controller.drives.cia402_modes.Motion`."""

    def __init__(self, motion):
        self.motion = motion
        self.phase = "idle"      # idle, search, approach, position, done, error, interrupted
        self.home = 0.0          # home position [rad, absolute joint angle]
        self.method = 0          # 0x6098 of the running procedure
        # the switch method's spec (see SWITCH_METHODS) and the reference target once found
        self.switch, self.direction, self.until, self.index = "home", 1, False, False
        self.target = 0.0        # [increments]

    @property
    def running(self) -> bool:
        return self.phase in ("search", "approach", "position")

    def stop(self) -> None:
        if self.running:
            self.phase = "interrupted"

    def interrupt(self) -> None:
        self.phase = "interrupted"

    # --- helpers ---------------------------------------------------------------------------

    def _joint_position(self) -> float:
        node = self.motion.node
        return (node.servo.position - node.servo.offset) / node.increments_per_rad

    def _signal(self, switch: str, q: float) -> bool:
        switches = self.motion.node.switches
        if switch == "home":
            return (q >= switches.home) if switches.home_above else (q < switches.home)
        if switch == "negative_limit":
            return q <= switches.negative_limit
        return q >= switches.positive_limit

    def start(self) -> None:
        """Controlword bit 4 rising edge in OPERATION ENABLED."""
        node = self.motion.node
        self.method = node.read_int(0x6098, 0)
        if self.method in CURRENT_POSITION_METHODS:
            self.home = self._joint_position()
            self.phase = "position"
            self.target = self.motion.p
            return
        spec = SWITCH_METHODS.get(self.method)
        if spec is None or getattr(node.switches, spec[0]) is None:
            self.phase = "error"
            return
        self.switch, self.direction, self.until, self.index = spec
        q = self._joint_position()
        self.phase = "search" if self._signal(self.switch, q) == self.until else "approach"

    def _home_of_edge(self) -> float:
        """The home position [rad] found at the edge of the switch."""
        node = self.motion.node
        edge = getattr(node.switches, self.switch)
        if not self.index:
            return edge
        per_rev = node.read_int(0x608F, 1)
        e = edge * node.increments_per_rad / per_rev          # motor revolutions, absolute
        k = math.floor(e) + 1 if self.direction > 0 else math.ceil(e) - 1
        return k * per_rev / node.increments_per_rad

    # --- one SYNC ----------------------------------------------------------------------------

    def step(self, p: float, v: float, dt: float, now: float) -> tuple[float, float]:
        """The reference ``(p, v)`` [increments, increments/s] after this period."""
        node = self.motion.node
        acc = max(1.0, float(node.read_int(0x609A, 0)))
        phase = self.phase
        if phase in ("search", "approach"):
            q = self._joint_position()
            lo, hi = node.travel
            if not lo - TRAVEL_MARGIN <= q <= hi + TRAVEL_MARGIN:
                self.phase = "error"
                return stopping_step(p, v, acc, dt)
            if phase == "search":
                if self._signal(self.switch, q) != self.until:
                    self.phase = phase = "approach"
                else:
                    speed = -self.direction * node.read_int(0x6099, 1)
            if phase == "approach":
                if self._signal(self.switch, q) == self.until:
                    self.home = self._home_of_edge()
                    self.target = self.home * node.increments_per_rad + node.servo.offset
                    self.phase = "position"
                    return self.step(p, v, dt, now)
                speed = self.direction * node.read_int(0x6099, 2)
            v1 = velocity_step(v, float(speed), acc, acc, dt)
            return p + 0.5 * (v + v1) * dt, v1
        if phase == "position":
            speed = max(1.0, float(node.read_int(0x6099, 2)))
            p, v, done = position_step(p, v, self.target, speed, acc, acc, dt)
            window = node.read_int(0x6067, 0)
            if done and abs(node.servo.position - self.target) <= window:   # the axis stands at home
                shift = node.read_int(0x607C, 0) - round(self.home * node.increments_per_rad) - node.servo.offset
                node.servo.set_position_offset(node.servo.offset + shift)
                self.phase = "done"
                return p + shift, 0.0
            return p, v
        return stopping_step(p, v, acc, dt)

    def status_bits(self) -> int:
        node = self.motion.node
        still = abs(node.servo.velocity) <= max(1, node.read_int(0x606F, 0))
        if self.phase == "error":
            return SW_HOMING_ERROR | (sm.SW_TARGET_REACHED if still else 0)
        if self.running:
            return 0
        if self.phase == "done" or (self.phase == "idle" and node.servo.homed):
            return SW_HOMING_ATTAINED | (sm.SW_TARGET_REACHED if still else 0)
        return sm.SW_TARGET_REACHED      # interrupted or not started
