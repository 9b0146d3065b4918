"""Executing a planned trajectory by time-scaling: override, hold and continue on the same path.

The planner gives joint samples ``q(t)`` on a grid. The executor keeps its own trajectory time
``tau`` and advances it by ``rate * dt`` each period, where ``rate`` follows
``override * (0 if held else 1) * cap`` through a jerk-limited :class:`~controller.runtime.kernel.ramp.Ramp`.
The setpoint is always ``q(tau)``: a hold slows down and stops *on* the path, continue speeds up
along the very same samples, and an override change during motion only changes how fast the path
is traversed. Since ``d/dt q(tau) = q'(tau) * rate``, the ramp's bounds are chosen from the
trajectory's own peak joint speeds so that the extra acceleration and jerk the scaling adds stay
within half the robot's limits.

The rate may be negative: the executor then runs the same time-scaling in reverse, back along
the very samples it came (backward stepping, ABB's StepBack). A target of the other sign ramps
the rate through zero, so the turn is as smooth as a hold and a continue. Going back it stops
at ``tau = 0``; a ``stop_at`` trajectory time (the start of the previous instruction,
:meth:`TrajectoryExecutor.previous_boundary`) is never crossed: where the path moves there (a
blended corner) the executor brakes in time and lands on it exactly (see
:meth:`TrajectoryExecutor._brake_plan`); where it is at rest (a FINE point) the path itself
stops there, at the planned timing.
"""

from __future__ import annotations

import math

import numpy as np

from controller.runtime.kernel.ramp import Ramp

#: Bounds of the time-scale ramp [1/s, 1/s^2]: a hold from full speed takes 0.1 to 0.6 s.
RATE_RATE = (2.0, 20.0)
RATE_ACCEL = (8.0, 400.0)
#: Joint speed [rad/s] below which the planned path counts as at rest at a stop (a FINE point
#: sampled a few milliseconds from its exact rest moves about 1e-3 rad/s there).
REST_SPEED = 0.01


def rate_limits(qd: np.ndarray, accel: np.ndarray, jerk: np.ndarray) -> tuple[float, float]:
    """Ramp bounds for a trajectory with joint velocities ``qd`` (N, 6) [rad/s].

    ``accel`` and ``jerk`` are the robot's (6,) limits; half of them is granted to the scaling.
    """
    peak = np.max(np.abs(qd), axis=0) if len(qd) else np.zeros(6)
    peak = np.maximum(peak, 1e-9)
    rate = float(np.min(0.5 * accel / peak))
    acc = float(np.min(0.5 * jerk / peak))
    return (float(np.clip(rate, *RATE_RATE)), float(np.clip(acc, *RATE_ACCEL)))


class TrajectoryExecutor:
    """Walk one trajectory's samples at a smoothly varying speed.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times [s], increasing, starting at 0.
    q : ndarray, shape (N, 6)
        Joint setpoints [rad].
    lines : ndarray of int, shape (N,), optional
        Program line of each sample (0 when unknown).
    file_index : ndarray of int, shape (N,), optional
        Program file of each sample (an index into the step's files): a CALLed program's line
        that bears the caller's number is still another instruction.
    rate, accel : bounds of the time-scale ramp (see :func:`rate_limits`).
    cap : largest time-scale allowed (< 1 when, e.g., T1 must slow a trajectory planned faster).
    start : trajectory time to start at [s] (continue after a reset re-enters mid-path).
    initial_rate : time-scale at the start. A trajectory starts at rest, so it may start at full
        rate (the planned timing exactly); entering mid-path needs 0 (ramp up from standstill).
    """

    def __init__(self, t: np.ndarray, q: np.ndarray, lines: np.ndarray | None = None,
                 rate: float = 4.0, accel: float = 40.0, cap: float = 1.0, start: float = 0.0,
                 initial_rate: float = 0.0, file_index: np.ndarray | None = None):
        t = np.asarray(t, dtype=float)
        q = np.asarray(q, dtype=float)
        if t.ndim != 1 or q.shape != (len(t), 6) or len(t) < 1:
            raise ValueError(f"trajectory needs t (N,) and q (N, 6), got {t.shape} and {q.shape}")
        self.t, self.q = t, q
        self.lines = np.zeros(len(t), dtype=int) if lines is None else np.asarray(lines, dtype=int)
        self.file_index = (np.zeros(len(t), dtype=int) if file_index is None or not len(file_index)
                           else np.asarray(file_index, dtype=int))
        if self.lines.shape != t.shape or self.file_index.shape != t.shape:
            raise ValueError(f"lines and file_index need shape {t.shape}, got "
                             f"{self.lines.shape} and {self.file_index.shape}")
        self.duration = float(t[-1])
        self.tau = min(max(float(start), 0.0), self.duration)
        self.cap = float(cap)
        self.ramp = Ramp(rate, accel, min(max(initial_rate, 0.0), self.cap))
        self._i = int(np.searchsorted(t, self.tau, side="right")) - 1
        self._plan: tuple | None = None    # (stop_at, direction, taus, dt) while braking onto a stop
        self._rest: dict[float, bool] = {}   # stop_at -> the path is at rest there

    @property
    def rate(self) -> float:
        """Present time-scale (trajectory seconds per controller second)."""
        return self.ramp.x

    @property
    def done(self) -> bool:
        return self.tau >= self.duration

    @property
    def at_start(self) -> bool:
        """Back at the trajectory's first sample (``tau = 0``)."""
        return self.tau <= 0.0

    @property
    def stopped(self) -> bool:
        """At rest on the path (held, or not started)."""
        return self.ramp.x == 0.0 and self.ramp.xd == 0.0

    @property
    def braking(self) -> bool:
        """Braking onto a ``stop_at`` (following the plan of :meth:`_brake_plan`)."""
        return self._plan is not None

    @property
    def index(self) -> int:
        """The sample at or just before the present trajectory time."""
        return max(self._i, 0)

    @property
    def line(self) -> int:
        return int(self.lines[max(self._i, 0)])

    def boundaries(self) -> np.ndarray:
        """Trajectory times [s] where an instruction starts (the line or the file changes), with
        0 and the end: shape (K,), increasing."""
        change = np.flatnonzero((self.lines[1:] != self.lines[:-1])
                                | (self.file_index[1:] != self.file_index[:-1])) + 1
        return np.unique(np.concatenate([[0.0], self.t[change], [self.duration]]))

    def previous_boundary(self, tau: float | None = None) -> float:
        """Where stepping back from ``tau`` (default: now) stops: the start of the instruction it
        is in, or of the one before when it stands at a start."""
        tau = self.tau if tau is None else float(tau)
        b = self.boundaries()
        before = b[b < tau - 1e-12]
        return float(before[-1]) if len(before) else 0.0

    def next_boundary(self, tau: float | None = None) -> float:
        """Where stepping forward from ``tau`` stops: the start of the next instruction."""
        tau = self.tau if tau is None else float(tau)
        b = self.boundaries()
        after = b[b > tau + 1e-12]
        return float(after[0]) if len(after) else self.duration

    def setpoint(self) -> np.ndarray:
        """``q(tau)`` by linear interpolation between the two samples around ``tau``."""
        t, i = self.t, self._i
        if i >= len(t) - 1:
            return self.q[-1].copy()
        i = max(i, 0)
        h = (self.tau - t[i]) / (t[i + 1] - t[i])
        return self.q[i] + h * (self.q[i + 1] - self.q[i])

    def step(self, dt: float, target_rate: float, stop_at: float | None = None) -> np.ndarray:
        """Advance one period ``dt`` [s] toward ``target_rate``; returns the setpoint.

        ``target_rate`` is clipped to ``[-cap, cap]``: 0 holds, a negative rate runs back along
        the path. ``stop_at`` [s] is a trajectory time not to be crossed in the direction of
        travel: the executor brakes so as to come to rest on it exactly (a hold or a lower
        target while it brakes keeps that braking: it is the ramp's quickest stop). Going
        forward the trajectory ends at ``duration`` (it is planned to end at rest), going back
        at 0; at an end or a stop the rate is 0 (:attr:`stopped`).
        """
        target = float(target_rate)
        if not math.isfinite(target) or not math.isfinite(dt) or dt <= 0:
            target, dt = 0.0, (dt if math.isfinite(dt) and dt > 0 else 0.0)   # never a NaN setpoint: hold
        target = min(max(target, -self.cap), self.cap)
        plan = self._plan
        if plan is not None and (plan[0] != stop_at or target * plan[1] < 0.0):
            self._plan = plan = None       # another stop or the other way: the ramp takes over
        if plan is not None:
            self._follow_plan()
            return self.setpoint()
        before = self.ramp.x
        state = (self.ramp.x, self.ramp.xd)
        rate = self.ramp.step(target, dt)
        if rate == 0.0 and before == 0.0:
            return self.setpoint()
        direction = 1.0 if rate + before > 0.0 else -1.0
        end = self.duration if direction > 0 else 0.0
        if stop_at is not None and (stop_at - self.tau) * direction > 0.0:
            end = min(end, stop_at) if direction > 0 else max(end, stop_at)
            moved = self.tau + 0.5 * (before + rate) * dt
            left = (end - moved) * direction
            if not self._rests_at(end) and left <= self._braking_bound(dt) and \
                    left <= self._braking_distance(dt):
                self.ramp.x, self.ramp.xd = state
                self._plan = (stop_at, direction) + self._brake_plan(end, dt)
                self._follow_plan()
                return self.setpoint()
        tau = self.tau + 0.5 * (before + rate) * dt
        if (tau - end) * direction >= 0.0:
            tau = end
            self.ramp.reset(0.0)   # at the end, the start or a stop: at rest on the path there
        self._move_to(tau)
        return self.setpoint()

    # --- braking onto a stop ---------------------------------------------------------------

    def _rests_at(self, tau: float) -> bool:
        """The planned path is (nearly) at rest at ``tau`` (a FINE point): arriving there at any
        rate stops the joints, so no braking is needed, as at the trajectory's ends."""
        if tau not in self._rest:
            t, q = self.t, self.q
            i = int(np.clip(np.searchsorted(t, tau), 0, len(t) - 1))
            lo, hi = max(i - 1, 0), min(i + 1, len(t) - 1)
            speed = 0.0
            for a, b in ((lo, i), (i, hi)):
                if b > a:
                    speed = max(speed, float(np.max(np.abs(q[b] - q[a]))) / (t[b] - t[a]))
            self._rest[tau] = speed <= REST_SPEED
        return self._rest[tau]

    def _braking_bound(self, dt: float) -> float:
        """An upper bound of the trajectory time [s] braking to rest from now travels."""
        r = self.ramp
        peak = abs(r.x) + r.xd * r.xd / (2.0 * r.accel)
        return peak * (r.stop_time() + 2.0 * dt)

    def _braking_distance(self, dt: float) -> float:
        """Trajectory time [s] travelled while braking to rest from the ramp's present state."""
        return float(np.sum(self._braking_steps(dt)))

    def _braking_steps(self, dt: float) -> np.ndarray:
        """The tau increments [s] (in the direction of travel) of braking to rest, period by
        period, as the ramp does it."""
        r = Ramp(self.ramp.rate, self.ramp.accel, self.ramp.x)
        r.xd = self.ramp.xd
        sign = 1.0 if r.x > 0.0 or (r.x == 0.0 and r.xd > 0.0) else -1.0
        steps, before = [], r.x
        while not (r.x == 0.0 and r.xd == 0.0) and len(steps) < 100_000:
            r.step(0.0, dt)
            steps.append(0.5 * (before + r.x) * dt * sign)
            before = r.x
        return np.maximum(np.array(steps), 0.0)

    def _brake_plan(self, end: float, dt: float) -> tuple:
        """The tau of each coming period while braking onto ``end``, landing on it exactly.

        The ramp's own braking increments ``d_k`` (k = 1..K) travel D, a little less than the
        distance R left (the step before still fitted); they are stretched by a smooth bump,
        ``d_k (1 + c sin^2(pi k / (K + 1)))`` with ``c`` such that they add up to R. The bump is 0
        at both ends, so the rate stays continuous and the added acceleration is of order
        ``c``, a few percent.
        """
        d = self._braking_steps(dt)
        remaining = abs(end - self.tau)
        if len(d) == 0:
            return (np.array([end]), dt)
        k = np.arange(1, len(d) + 1)
        w = np.sin(np.pi * k / (len(d) + 1)) ** 2
        weight = float(np.sum(d * w))
        c = (remaining - float(np.sum(d))) / weight if weight > 0.0 else 0.0
        stretched = d * (1.0 + max(c, -1.0) * w)
        taus = self.tau + math.copysign(1.0, end - self.tau) * np.cumsum(stretched)
        taus[-1] = end
        return (taus, dt)

    def _follow_plan(self) -> None:
        """One period of the braking plan: tau, and the ramp's state to match it (so that the
        ramp takes over smoothly when the plan is dropped)."""
        stop, direction, taus, dt = self._plan
        rate = (float(taus[0]) - self.tau) / dt
        self._move_to(float(taus[0]))
        if len(taus) == 1:
            self._plan = None
            self.ramp.reset(0.0)
            return
        self._plan = (stop, direction, taus[1:], dt)
        self.ramp.xd = (rate - self.ramp.x) / dt
        self.ramp.x = rate

    def _move_to(self, tau: float) -> None:
        self.tau = min(max(tau, 0.0), self.duration)
        t = self.t
        while self._i < len(t) - 1 and t[self._i + 1] <= self.tau:
            self._i += 1
        while self._i > 0 and t[self._i] > self.tau:
            self._i -= 1
