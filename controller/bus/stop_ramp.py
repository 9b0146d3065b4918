"""The master's own stop: a setpoint ramp that no other node can change, and its watch.

A quick stop used to be the drives' business: controlword "quick stop", and each drive ramped
down with its quick-stop deceleration 0x6085. Another node that wrote 0x6085 = 1 inc/s² made
that stop a runaway (issue 25, item 1: J4 from -90° to -341° in 4 s, past its limit).
Now an axis that is in OPERATION ENABLED when the stop comes is stopped by the master itself:
its setpoints (cyclic synchronous position) ramp down from the last sent velocity at the
deceleration the master configured, which lives in the master.

The ramp's last setpoint is held until the axis stands (its actual speed below the standstill
speed); then the drive is disabled, as its own quick stop would end (its quick-stop ramp, which
another node may have changed, is never used: at 1 inc/s² it crept on for ever).

A stop started with ``hold`` (a collision stop followed by a retract, see
:mod:`controller.runtime.kernel.retract`) leaves its axis enabled at its last setpoint once it
stands, for the controller to move it again; the controller disables it when done.

Whatever stops an axis (this ramp or the drive's own quick stop), :class:`StopRamp` watches
that it slows down as commanded: its actual speed must stay below the ramp's speed plus
:data:`SPEED_MARGIN` of its starting speed until the ramp's end plus :data:`SETTLE_TIME`, and
below the standstill speed after; an axis above that bound for :data:`LATE_CYCLES` cycles in a
row has power removed (disable voltage: the brake closes), with an alarm (0xFF24).
"""

from __future__ import annotations

import math

from controller.fieldbus import cia402 as sm

#: Share of the starting speed an axis may run above its ramp before it counts as not slowing.
SPEED_MARGIN = 0.10
#: [s] after the ramp's end the axis must stand (its position loop settles meanwhile).
SETTLE_TIME = 0.15
#: Cycles in a row above the bound that remove power.
LATE_CYCLES = 3


class StopRamp:
    """Per-axis setpoint ramps to standstill and the watch over them (increments, seconds).

    Parameters
    ----------
    decel : sequence of float, length n
        The master's quick-stop deceleration per axis [increments/s²].
    standstill : sequence of float, length n
        The speed below which an axis stands [increments/s].
    period : float
        The cycle period [s].
    """

    def __init__(self, decel, standstill, period: float):
        self.decel = [max(1.0, float(a)) for a in decel]
        self.standstill = [float(v) for v in standstill]
        self.period = float(period)
        n = len(self.decel)
        self.ramping = [False] * n      # the master generates this axis's setpoints
        self.watched = [False] * n      # a stop is in progress on this axis
        self.hold = [False] * n         # once it stands, the axis stays enabled (not disabled)
        self._x = [0.0] * n
        self._v = [0.0] * n
        self._v0 = [0.0] * n
        self._t = [0.0] * n
        self._over = [0] * n

    def start(self, i: int, position: float, velocity: float, ramp: bool, hold: bool = False) -> None:
        """A stop of axis ``i`` (0-based) from ``position`` [inc] at ``velocity`` [inc/s];
        ``ramp``: the master ramps its setpoints (else the drive stops it; only watched);
        ``hold``: it stays enabled once it stands (see the module docstring)."""
        if self.watched[i]:
            return
        self.ramping[i], self.watched[i], self.hold[i] = ramp, True, hold and ramp
        self._x[i], self._v[i], self._v0[i] = float(position), float(velocity), abs(float(velocity))
        self._t[i] = 0.0
        self._over[i] = 0

    def cancel(self, i: int) -> None:
        self.ramping[i] = self.watched[i] = False

    def next_target(self, i: int, speed: float) -> tuple[int, bool]:
        """The setpoint of axis ``i`` for this cycle [inc], and whether the ramp is done: its
        setpoint stands and so does the axis (``speed``, its actual speed [inc/s])."""
        v, dv = self._v[i], self.decel[i] * self.period
        if v == 0.0:
            return round(self._x[i]), abs(speed) <= self.standstill[i]
        v = math.copysign(max(abs(v) - dv, 0.0), v)
        # the mean of the two velocities: a ramp that ends exactly where it stands still
        self._x[i] += 0.5 * (self._v[i] + v) * self.period
        self._v[i] = v
        return round(self._x[i]), False

    def check(self, i: int, speed: float) -> bool:
        """After a cycle of a stop: ``speed`` the axis's actual speed [inc/s]; True when it
        does not slow down as commanded (the caller removes power)."""
        self._t[i] += self.period
        ramp_end = self._v0[i] / self.decel[i]
        if self._t[i] <= ramp_end + SETTLE_TIME:
            bound = (max(self._v0[i] - self.decel[i] * self._t[i], 0.0) + SPEED_MARGIN * self._v0[i]
                     + self.standstill[i])
        else:
            bound = self.standstill[i]
        self._over[i] = self._over[i] + 1 if abs(speed) > bound else 0
        return self._over[i] >= LATE_CYCLES

    def watch(self, states, fresh, speeds) -> list[int]:
        """After a cycle: the axes (0-based) in a stop that do not slow down as commanded (the
        caller removes their power); ``states``, ``fresh``, ``speeds`` [inc/s] per axis.
        A stop ends once its axis is disabled or faulted (no power left to remove)."""
        bad = []
        for i, watched in enumerate(self.watched):
            if not watched:
                continue
            if states[i] not in (sm.OPERATION_ENABLED, sm.QUICK_STOP_ACTIVE):
                self.cancel(i)
            elif fresh[i] and self.check(i, speeds[i]):
                self.cancel(i)
                bad.append(i)
        return bad
