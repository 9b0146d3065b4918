"""The drive's internal profile generator: one SYNC period of a trapezoidal ramp at a time.

Profile position (0x6060 = 1), profile velocity (3) and homing (6) do not get a set-point every
SYNC like the cyclic modes: the drive plans its own reference from the target, the profile
velocity and the acceleration/deceleration (CiA 402 "linear ramp", motion profile type
0x6086 = 0). The generator is stepped once per SYNC with the interpolation period, in drive
units (increments, increments/s, increments/s^2), and hands its reference position to the
axis model, which follows it with its position loop exactly as it follows a CSP target.

Each step is stateless apart from ``(p, v)``, so a new target, speed or deceleration takes
effect at the next SYNC (change set immediately, halt, a quick stop ramp).
"""

from __future__ import annotations

import math


def velocity_step(v: float, v_target: float, acceleration: float, deceleration: float,
                  dt: float) -> float:
    """The reference velocity after one period ramping from ``v`` towards ``v_target``.

    Parameters
    ----------
    v, v_target : float
        Present and wanted velocity [increments/s].
    acceleration, deceleration : float
        Ramps [increments/s^2] used while the speed grows and while it shrinks (a change of
        sign first decelerates to 0).
    dt : float
        Period [s].

    Returns
    -------
    float
        The new velocity [increments/s]; exactly ``v_target`` once it is within one step.
    """
    speeding_up = v_target * v >= 0.0 and abs(v_target) > abs(v)
    rate = (acceleration if speeding_up else deceleration) * dt
    if abs(v_target - v) <= rate:
        return v_target
    return v + math.copysign(rate, v_target - v)


def position_step(p: float, v: float, target: float, v_max: float, acceleration: float,
                  deceleration: float, dt: float) -> tuple[float, float, bool]:
    """One period of a trapezoidal move from ``(p, v)`` to ``target``, ending at rest.

    The velocity ramps to ``v_max`` with ``acceleration`` and back to 0 with ``deceleration``
    so that the move stops on ``target``, never beyond it: the braking starts in the period
    after which braking still ends on the target. A move whose present velocity cannot be
    stopped before the target (a closer target set immediately) brakes with ``deceleration``,
    passes it and comes back, as CiA 402 drives do.

    Parameters
    ----------
    p, v : float
        Reference position [increments] and velocity [increments/s].
    target : float
        [increments].
    v_max, acceleration, deceleration : float
        Positive [increments/s], [increments/s^2].
    dt : float
        Period [s].

    Returns
    -------
    (p, v, done) : tuple of float, float, bool
        The new reference and whether it has arrived (then ``p == target`` and ``v == 0``).
    """
    s = target - p
    if abs(s) < 0.5 and abs(v) <= deceleration * dt:
        return target, 0.0, True
    direction = 1.0 if s > 0 else -1.0
    toward = v * direction
    v_end = _stoppable_speed(abs(s), toward, deceleration, dt)
    too_fast = toward - deceleration * dt > v_end          # cannot slow down enough: brake,
    if too_fast:                                          # overshoot and come back
        v1 = velocity_step(v, 0.0, acceleration, deceleration, dt)
    else:
        v1 = velocity_step(v, direction * min(v_max, v_end), acceleration, deceleration, dt)
        if v1 * direction > v_end:
            v1 = direction * v_end
    p1 = p + 0.5 * (v + v1) * dt
    if not too_fast and (target - p1) * direction <= 0.5:
        return target, 0.0, True
    return p1, v1, False


def _stoppable_speed(distance: float, toward: float, deceleration: float, dt: float) -> float:
    """The fastest speed at the end of this period from which the ramp still stops within
    ``distance`` [increments]: braking from ``v1`` in whole periods covers ``v1**2 / (2 d)``,
    and this period itself covers ``(toward + v1) dt / 2``, so ``v1`` solves
    ``v1**2 / (2 d) + v1 dt / 2 = distance - toward dt / 2`` (the speed that is just stoppable
    from where the period starts would be one period too late: the move would overshoot by
    the distance of one cycle at full speed)."""
    room = distance - 0.5 * toward * dt
    if room <= 0.0:
        return 0.0
    half = 0.5 * deceleration * dt
    return math.sqrt(half * half + 2.0 * deceleration * room) - half


def stopping_step(p: float, v: float, deceleration: float, dt: float) -> tuple[float, float]:
    """One period of braking to standstill with ``deceleration`` [increments/s^2]."""
    v1 = velocity_step(v, 0.0, deceleration, deceleration, dt)
    return p + 0.5 * (v + v1) * dt, v1
