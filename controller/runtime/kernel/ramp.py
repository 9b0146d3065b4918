"""A jerk-limited ramp: the smooth way every speed in the cabinet changes.

:class:`Ramp` moves a value ``x`` toward a target with its rate ``xd`` and the rate's rate bounded
(``|xd| <= rate``, ``|xdd| <= accel``), time-optimally, one period at a time; ``xd`` is continuous.
The executor ramps the trajectory's time-scale with it (override, hold, continue), the jogger its
speed fraction. When ``x`` scales a motion (``q(t) = path(x)``, or ``qd = x * v``), a continuous
``xd`` keeps the joint acceleration continuous and a bounded ``xdd`` keeps the jerk bounded.
"""

from __future__ import annotations

import math


class Ramp:
    """Track a target value with bounded first and second derivatives.

    Parameters
    ----------
    rate : bound on ``|dx/dt|`` [1/s].
    accel : bound on ``|d^2x/dt^2|`` [1/s^2].
    value : the starting value (at rest).
    """

    def __init__(self, rate: float, accel: float, value: float = 0.0):
        if rate <= 0 or accel <= 0:
            raise ValueError(f"ramp bounds must be positive, got rate={rate}, accel={accel}")
        self.rate = float(rate)
        self.accel = float(accel)
        self.x = float(value)
        self.xd = 0.0

    def reset(self, value: float) -> None:
        self.x = float(value)
        self.xd = 0.0

    @property
    def at_rest(self) -> bool:
        return self.xd == 0.0

    def step(self, target: float, dt: float) -> float:
        """Advance one period ``dt`` [s] toward ``target``; returns the new value."""
        e = target - self.x
        a, r = self.accel, self.rate
        if abs(e) <= 0.5 * a * dt * dt and abs(self.xd) <= a * dt:
            self.x, self.xd = float(target), 0.0
            return self.x
        # the largest rate from which decelerating at ``accel`` (this step's travel included)
        # still stops at the target: the discrete time-optimal switching curve
        sgn = 1.0 if e > 0 else -1.0
        v_old = self.xd * sgn
        disc = (0.5 * a * dt) ** 2 + a * (2.0 * abs(e) - v_old * dt)
        v_want = min(r, -0.5 * a * dt + math.sqrt(disc)) if disc > 0 else -r
        v_new = max(v_old - a * dt, min(v_old + a * dt, v_want))
        xd_new = v_new * sgn
        x_new = self.x + 0.5 * (self.xd + xd_new) * dt
        # landing on (or past) the target with a small rate: settle there
        if (target - x_new) * e <= 0.0 and abs(xd_new) <= a * dt:
            x_new, xd_new = float(target), 0.0
        self.x, self.xd = x_new, xd_new
        return self.x

    def stop_time(self) -> float:
        """Upper bound of the time [s] to bring ``x`` from its present state to 0 and rest."""
        a, r = self.accel, self.rate
        x = abs(self.x) + self.xd * abs(self.xd) / (2 * a) * (1 if self.x >= 0 else -1)
        x = max(x, 0.0)
        t_kill = abs(self.xd) / a
        t_travel = 2.0 * math.sqrt(x / a) if x <= r * r / a else x / r + r / a
        return t_kill + t_travel
