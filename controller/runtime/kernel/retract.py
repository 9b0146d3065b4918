"""The reaction after a collision stop: a short retract back along the path (opt-in).

After a collision the arm stands pressed against what it hit; the vendors offer to relieve
that: ABB's motion supervision backs off along the path, FANUC's collision guard retracts.
Here, with a retract distance set (``set_collision_retract``, or a program's ``SUPERVISION(...)
RETRACT=5mm`` in its section), a collision stop goes so:

1. with collision supervision on, the kernel keeps the setpoints it sent in the moving states
   (:meth:`record`: a trail of the last :data:`TRAIL` periods, one copy of six numbers a
   period, so a section's retract has the path from before the section too);
2. the collision's stop is the master's quick stop with ``hold``: each axis ramps down as
   without a retract, but stays enabled where it stands (:meth:`engage`);
3. while the stop ramps, the way back along the trail is worked out (:class:`TrailWalk`, a
   chunk a period), by the distance measured at the active tool's tip; once every axis
   stands it is joined to where the arm is and time-scaled (:func:`time_scale`) at
   :data:`SPEED` with :data:`ACCEL` (lower where a joint would need more than
   :data:`JOINT_SHARE` of its velocity limit), and sent period by period (:meth:`setpoint`);
4. at its end the drives are disabled as a stop without a retract ends them (brakes closed);
   the collision alarm stays, the cabinet in FAULT until reset. Anything else on the way (a
   reset, an E-stop, an axis not enabled after the ramp) ends the retract where it is.

The trail is the path as commanded (a program's or a jog's): the retract goes back the way the
tool came, never through a shortcut, and never further back than the trail reaches.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from controller.fieldbus import cia402 as sm
from controller.robot.sensitivity import MAX_RETRACT
from controller.runtime.kernel.states import State

#: [m/s], [m/s²] the tool tip's speed and acceleration on the way back (reduced speed: a tenth
#: of T1's 250 mm/s).
SPEED = 0.025
ACCEL = 0.25
#: Share of each joint's velocity limit the retract may use.
JOINT_SHARE = 0.10
#: Periods of setpoints kept (16 s at 4 ms: 50 mm at 3 mm/s or faster).
TRAIL = 4096
#: The states in which the setpoint moves along a path (kept in the trail).
MOVING = (State.RUNNING, State.HELD, State.JOGGING)
#: Trail setpoints whose tool tip is worked out in one period (see :class:`TrailWalk`).
CHUNK = 64


def check_distance(distance_mm: float) -> float:
    """A retract distance [mm] -> [m]; ValueError unless 0 (off) to MAX_RETRACT."""
    d = float(distance_mm)
    if not (math.isfinite(d) and 0.0 <= d <= MAX_RETRACT * 1e3):
        raise ValueError(f"the retract distance is 0 (off) to {MAX_RETRACT * 1e3:g} mm, got {distance_mm!r}")
    return d * 1e-3


class TrailWalk:
    """The way back along ``trail`` (M setpoints (6,) [rad], oldest first, the last the newest)
    for ``distance`` [m] of the tool tip's path, worked out :data:`CHUNK` setpoints a period
    (:meth:`step`, while the stop ramps: no period does it all) and joined to where the arm came
    to rest (:meth:`finish`)."""

    def __init__(self, trail: list, distance: float, robot, tool):
        self.trail, self.distance, self.robot, self.tool = trail, float(distance), robot, tool
        self._points: list[np.ndarray] = []
        self._tips: list[np.ndarray] = []
        self._along: list[np.ndarray] = []     # tip path from the newest setpoint [m]
        self._taken = 0
        self._length = 0.0

    @property
    def done(self) -> bool:
        """As much of the trail is walked as the distance needs (or all of it)."""
        return self._length > self.distance or self._taken >= len(self.trail)

    def step(self) -> None:
        """The next :data:`CHUNK` setpoints back: their tool tips and path lengths."""
        if self.done:
            return
        newest = len(self.trail) - self._taken            # the chunk: trail[oldest:newest], newest first
        chunk = np.asarray(self.trail[max(newest - CHUNK, 0):newest], dtype=float).reshape(-1, 6)[::-1]
        self._taken += len(chunk)
        tip = self.robot.fk(chunk, tool=self.tool)[:, :3, 3]
        before = self._tips[-1][-1:] if self._tips else tip[:1]
        along = self._length + np.cumsum(np.linalg.norm(np.diff(np.vstack([before, tip]), axis=0), axis=1))
        self._points.append(chunk)
        self._tips.append(tip)
        self._along.append(along)
        self._length = float(along[-1])

    def finish(self, q_rest: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The joint waypoints (K, 6) [rad] from ``q_rest`` back along the trail until the tip
        has gone the distance (the trail's start if it is shorter): ``q_rest``, the trail's
        setpoints back, the interpolated end; and the tip's path length at each (K,) [m]."""
        while not self.done:
            self.step()
        rest = np.asarray(q_rest, dtype=float)[None]
        if not self._points:
            return rest, np.zeros(1)
        tip = self.robot.fk(rest, tool=self.tool)[:, :3, 3]
        join = float(np.linalg.norm(tip[0] - self._tips[0][0]))
        q = np.vstack([rest, *self._points])
        s = np.concatenate([[0.0], join + np.concatenate(self._along)])
        if s[-1] <= self.distance:
            return q, s
        k = int(np.searchsorted(s, self.distance))         # s[k-1] < distance <= s[k]
        share = (self.distance - s[k - 1]) / max(s[k] - s[k - 1], 1e-12)
        end = q[k - 1] + share * (q[k] - q[k - 1])
        return np.vstack([q[:k], end[None]]), np.append(s[:k], self.distance)


def time_scale(waypoints: np.ndarray, s: np.ndarray, robot, period: float) -> np.ndarray:
    """Setpoints (N, 6) [rad], one a period, along ``waypoints`` (K, 6) whose tool tip has gone
    ``s`` (K,) [m] at each: a trapezoidal profile of the tip's path length at :data:`SPEED` and
    :data:`ACCEL`, slower where a joint would exceed :data:`JOINT_SHARE` of its velocity limit;
    ends at the last waypoint."""
    length = float(s[-1])
    if length <= 1e-9:
        return waypoints[-1:].copy()
    ds = np.diff(s)
    dq = np.abs(np.diff(waypoints, axis=0))
    moving = ds > 1e-12
    slope = np.max(dq[moving] / ds[moving, None], axis=0) if moving.any() else np.zeros(6)   # rad per m
    cap = JOINT_SHARE * np.asarray(robot.limits.velocity, dtype=float)
    speed = min(SPEED, float(np.min(np.where(slope > 0, cap / np.maximum(slope, 1e-12), np.inf))))
    t_acc = speed / ACCEL
    if ACCEL * t_acc * t_acc > length:                   # a triangle: it never reaches the speed
        t_acc = math.sqrt(length / ACCEL)
        speed = ACCEL * t_acc
    duration = 2.0 * t_acc + (length - speed * t_acc) / speed
    t = np.arange(1, math.ceil(duration / period) + 1) * period
    t = np.minimum(t, duration)
    accel_part = 0.5 * ACCEL * np.minimum(t, t_acc) ** 2
    cruise = speed * np.clip(t - t_acc, 0.0, duration - 2.0 * t_acc)
    braking = np.clip(t - (duration - t_acc), 0.0, t_acc)
    path = np.minimum(accel_part + cruise + speed * braking - 0.5 * ACCEL * braking ** 2, length)
    path[-1] = length
    return np.column_stack([np.interp(path, s, waypoints[:, j]) for j in range(waypoints.shape[1])])


class CollisionRetract:
    """The retract of one kernel (see the module docstring).

    Parameters
    ----------
    kernel : MotionKernel (its ``robot``, ``master``, ``machine``, ``period``, ``log``).
    """

    def __init__(self, kernel):
        self.kernel = kernel
        #: [m] the cabinet's retract distance (0: off), and a program section's (None: none)
        self.base = 0.0
        self.section: float | None = None
        self._trail: deque[np.ndarray] = deque(maxlen=TRAIL)
        self._plan: np.ndarray | None = None     # the retract's setpoints, once planned
        self._next = 0
        self._tool = None
        self._walk: TrailWalk | None = None      # the way back, from the trail when it came
        self._length = 0.0                        # [m] the planned way back along the path
        self.engaged = False                      # a collision stop with a retract is under way
        #: [mm] how far back along the path the last retract went (None: none, or cut short)
        self.last_mm: float | None = None

    @property
    def distance(self) -> float:
        """[m] in force: the section's, else the cabinet's (0: off)."""
        return self.base if self.section is None else self.section

    def cycle(self, q: np.ndarray, fb) -> np.ndarray:
        """Each period, the setpoint ``q`` (6,) [rad] the supervisor gives: what goes out
        instead while a retract is engaged (:meth:`setpoint`); else kept in the trail when the
        arm moves and collision supervision is on (the dynamics plant)."""
        if self.engaged:
            return self.setpoint(fb)
        k = self.kernel
        if k.physical and k.machine.state in MOVING:
            self.record(q)
        return q

    def record(self, q: np.ndarray) -> None:
        """The setpoint (6,) [rad] sent this period (a moving state): the trail's newest."""
        self._trail.append(q.copy())

    def engage(self, tool) -> bool:
        """A collision stop starts: True when a retract follows it (armed, a trail to go back
        along), then the stop must hold the axes enabled (the master's ``quick_stop(hold=True)``)."""
        if self.distance <= 0.0 or not self._trail:
            return False
        self._tool = np.array(tool, dtype=float)
        self._walk = TrailWalk(list(self._trail), self.distance, self.kernel.robot, self._tool)
        self._trail.clear()                               # what comes after is a new path
        self._plan, self._next, self.engaged, self.last_mm = None, 0, True, None
        return True

    def setpoint(self, fb) -> np.ndarray:
        """This period's setpoint while engaged: the targets sent last (held) while the stop
        ramps, then the retract's, then (its end) the drives are disabled."""
        k = self.kernel
        if k.machine.state != State.FAULT:               # reset, E-stop: it ends where it is
            self._end(None)
            return fb.target
        if self._plan is None:
            if any(k.master.stop_ramp.ramping) or not self._walk.done:
                self._walk.step()
                return fb.target
            if any(s != sm.OPERATION_ENABLED for s in fb.state):
                self._end("an axis was not enabled after the stop")
                return fb.target
            waypoints, along = self._walk.finish(fb.position)
            self._plan, self._length = time_scale(waypoints, along, k.robot, k.period), float(along[-1])
        q = self._plan[min(self._next, len(self._plan) - 1)]
        self._next += 1
        if self._next > len(self._plan):
            self._end("")
        return q

    def _end(self, why: str | None) -> None:
        """The retract is over (``why`` None: cut short by a state change, "" done, else the
        reason it did not run): the drives are disabled, as a stop without a retract ends."""
        k = self.kernel
        self.engaged = False
        if why is None:
            return
        if self._plan is not None:
            self.last_mm = round(self._length * 1e3, 3)
        k.master.quick_stop()                             # at standstill: disabled at once
        k.log(f"collision retract: {why}" if why else
              f"collision retract: {self.last_mm:g} mm back along the path, drives off")
        self._plan = None
