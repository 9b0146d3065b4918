"""Jogging: moving the robot by hand, axis by axis (joint) or along world or tool axes.

Continuous jog (:class:`ContinuousJog`) moves while the pendant keeps repeating the command. Its
speed is a fraction ``s`` of the jog speed that follows a jerk-limited
:class:`~controller.runtime.kernel.ramp.Ramp`, so it starts and stops with bounded jerk. Each period it
checks how long a stop from the present state takes and starts stopping early enough to be at
rest :data:`JOG_DEADLINE` after the last refresh: a lost pendant never moves the robot further.

Cartesian jog integrates a reference TCP pose along the jogged axis and solves it with
``robot.ik_nearest(T, q_near)`` each period; near a singularity (small singular value of the Jacobian) it
slows down and then stops with a message, and it stops before any joint reaches its limit.

Incremental jog (:func:`incremental_path`) plans one short jerk-limited move of 0.01-10 mm or
degrees as joint samples, which the controller executes like any trajectory.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controller.errors import IKError, JogError
from controller.motion.scurve import plan_scurve
from controller.runtime.kernel import alarm_list as alarms
from controller.runtime.kernel.operating_modes import T1_TCP_SPEED
from controller.runtime.kernel.ramp import Ramp

#: Jog speeds at 100 %: joints as a fraction of their maximum, the TCP in m/s and rad/s.
JOINT_FRACTION = 0.10
LINEAR_SPEED = 0.100
ANGULAR_SPEED = math.radians(20.0)
#: Cartesian jog ramp of the speed fraction [1/s, 1/s^2]: at rest 0.1 s after a stop from 100 %
#: (2 m/s^2 and 40 m/s^3 at 100 mm/s).
CARTESIAN_RAMP = (20.0, 400.0)
#: A continuous jog is at rest this long after its last refresh [s].
JOG_DEADLINE = 0.200
#: Joints stop this far before their limits [rad].
LIMIT_MARGIN = math.radians(0.5)
#: Singularity guard on the smallest singular value of the (length-scaled) Jacobian.
SIGMA_SLOW = 0.20
SIGMA_STOP = 0.03
CHARACTERISTIC_LENGTH = 0.5  # m: makes linear and angular Jacobian rows comparable

CARTESIAN_AXES = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class JogSpec:
    """What to jog: ``frame`` joint/world/tool, ``axis`` 0-based index (joint or x..rz),
    ``direction`` +1/-1, ``speed`` fraction (0, 1] of the jog speed."""

    frame: str
    axis: int
    direction: int
    speed: float

    @staticmethod
    def from_command(frame: str, axis: int | str, direction: int, speed_percent: float) -> "JogSpec":
        if not (isinstance(speed_percent, (int, float)) and math.isfinite(speed_percent) and 1 <= speed_percent <= 100):
            raise JogError(f"jog: speed must be a finite 1..100 %, got {speed_percent!r}")
        if direction not in (1, -1):
            raise JogError(f"jog: direction must be +1 or -1, got {direction!r}")
        index = axis - 1 if frame == "joint" else CARTESIAN_AXES.index(axis)
        return JogSpec(frame, int(index), int(direction), float(speed_percent) / 100.0)

    def describe(self, robot) -> str:
        name = robot.joint_names[self.axis] if self.frame == "joint" else CARTESIAN_AXES[self.axis]
        return f"{self.frame} {name}{'+' if self.direction > 0 else '-'}"


def singularity_measure(robot, q: np.ndarray, tool: np.ndarray | None = None) -> float:
    """Smallest singular value of the Jacobian with its linear rows divided by 0.5 m."""
    J = robot.jacobian(q, tool).copy()
    J[:3] /= CHARACTERISTIC_LENGTH
    return float(np.linalg.svd(J, compute_uv=False)[-1])


def _unit_twist(spec: JogSpec, world2tcp: np.ndarray, axes: np.ndarray | None = None) -> np.ndarray:
    """World twist (v, w) (6,) of a unit jog along ``spec``'s axis (tool axes rotate with the TCP;
    world axes are those of the user frame ``axes`` (3, 3) when one is given)."""
    e = np.zeros(3)
    e[spec.axis % 3] = spec.direction
    if spec.frame == "tool":
        e = world2tcp[:3, :3] @ e
    elif axes is not None:
        e = np.asarray(axes, dtype=float)[:3, :3] @ e
    twist = np.zeros(6)
    twist[(0 if spec.axis < 3 else 3):(3 if spec.axis < 3 else 6)] = e
    return twist


def _rotation(omega: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector ``omega`` (3,) [rad] (Rodrigues)."""
    angle = float(np.linalg.norm(omega))
    if angle < 1e-12:
        return np.eye(3)
    k = omega / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


class ContinuousJog:
    """One continuous jog: call :meth:`step` every period until :attr:`finished`.

    Parameters
    ----------
    robot : RobotModel
    spec : JogSpec
    q : ndarray (6,)
        Joints at the start [rad] (the last setpoint).
    now : float
        Controller time of the command [s].
    reduced : bool
        T1: cap the TCP speed at 250 mm/s.
    tool : ndarray (4, 4), optional
        flange2tcp of the active tool (a named one of tools.yaml); the robot's own by default.
    axes : ndarray (3, 3), optional
        Rotation of the active user frame: a "world" jog moves along its axes.
    """

    def __init__(self, robot, spec: JogSpec, q: np.ndarray, now: float, reduced: bool,
                 tool: np.ndarray | None = None, axes: np.ndarray | None = None):
        self.robot = robot
        self.spec = spec
        self.tool = tool
        self.axes = axes
        self.names: tuple = (None, None)   # the named tool and frame, as the jog command gave them
        self.reduced = reduced
        self.q = np.array(q, dtype=float)
        self.last_refresh = now
        self.stopping = False
        self._rested = False
        self.message: str | None = None
        self.alarm_code: int | None = None
        lim = robot.limits
        if spec.frame == "joint":
            i = spec.axis
            self.speed = float(lim.velocity[i] * JOINT_FRACTION)
            rate, accel = lim.acceleration[i] / self.speed, lim.jerk[i] / self.speed
        else:
            self.speed = LINEAR_SPEED if spec.axis < 3 else ANGULAR_SPEED
            rate, accel = CARTESIAN_RAMP
        self.ramp = Ramp(rate, accel, 0.0)
        self.T_ref = robot.fk(self.q, tool)
        self._check_start()

    # --- commands -------------------------------------------------------------------------

    def refresh(self, now: float) -> None:
        self.last_refresh = now

    def stop(self, message: str | None = None, code: int | None = None) -> None:
        """Ramp down now (jog_stop, enabling released, a guard)."""
        self.stopping = True
        if message and self.message is None:
            self.message, self.alarm_code = message, code

    @property
    def finished(self) -> bool:
        return self._rested

    @property
    def fraction(self) -> float:
        """Present speed as a fraction of the jog speed (after the ramp)."""
        return self.ramp.x

    # --- the cycle ------------------------------------------------------------------------

    def step(self, now: float, dt: float) -> np.ndarray:
        """One period: the next joint setpoint (6,) [rad]."""
        # refreshes late: slow down so as to be at rest by the deadline (a refresh re-arms it)
        expiring = now + self.ramp.stop_time() + 2 * dt >= self.last_refresh + JOG_DEADLINE
        target = 0.0 if (self.stopping or expiring) else self.spec.speed * self._guard_factor()
        before = self.ramp.x
        s = self.ramp.step(target, dt)
        if s == 0.0 and self.ramp.xd == 0.0 and (self.stopping or expiring):
            self._rested = True
        ds = 0.5 * (before + s) * dt   # integral of the fraction over this period
        if ds == 0.0:
            return self.q.copy()
        if self.spec.frame == "joint":
            self._step_joint(ds)
        else:
            self._step_cartesian(ds, dt)
        return self.q.copy()

    def _step_joint(self, ds: float) -> None:
        i, lim = self.spec.axis, self.robot.limits
        q = self.q.copy()
        q[i] += self.spec.direction * self.speed * ds
        q[i] = min(max(q[i], lim.lower[i] + LIMIT_MARGIN * 0.5), lim.upper[i] - LIMIT_MARGIN * 0.5)
        self.q = q

    def _advanced(self, distance: float) -> np.ndarray:
        """The reference pose moved ``distance`` (m or rad) along the jogged axis."""
        twist = _unit_twist(self.spec, self.T_ref, self.axes) * distance
        T = self.T_ref.copy()
        T[:3, 3] += twist[:3]
        T[:3, :3] = _rotation(twist[3:]) @ T[:3, :3]
        return T

    def _step_cartesian(self, ds: float, dt: float) -> None:
        T = self._advanced(self.speed * ds)
        try:
            q_new = self.robot.ik_nearest(T, self.q, tool=self.tool)
        except IKError as exc:
            self._halt(f"jog {self.spec.describe(self.robot)} stopped: {exc}", exc.reason)
            return
        step = np.abs(q_new - self.q)
        jump = self.robot.limits.velocity * dt * 1.5
        if np.any(step > jump):
            j = int(np.argmax(step / jump))
            self._halt(f"jog {self.spec.describe(self.robot)} stopped: {self.robot.joint_names[j]} would "
                       f"have to jump {math.degrees(step[j]):.1f} deg (a singularity or a change of "
                       "arm configuration is ahead); jog a joint instead", "singular")
            return
        self.q, self.T_ref = q_new, T

    def _halt(self, message: str, reason: str) -> None:
        code = alarms.JOG_JOINT_LIMIT if reason == "joint_limit" else alarms.JOG_SINGULARITY
        self.stop(message, code)
        self.ramp.reset(0.0)   # the pose cannot be followed: stay at the last reachable setpoint

    # --- guards ---------------------------------------------------------------------------

    def _joint_velocity_unit(self) -> np.ndarray:
        """Joint velocity (6,) at full jog speed (fraction 1) at the present joints."""
        if self.spec.frame == "joint":
            v = np.zeros(6)
            v[self.spec.axis] = self.spec.direction * self.speed
            return v
        J = self.robot.jacobian(self.q, self.tool)
        twist = _unit_twist(self.spec, self.T_ref, self.axes) * self.speed
        return np.linalg.lstsq(J, twist, rcond=None)[0]

    def _guard_factor(self) -> float:
        """Largest allowed fraction (0..1) from joint limits, joint speeds, T1 and singularities."""
        lim = self.robot.limits
        factor = 1.0
        qd = self._joint_velocity_unit()
        # joint speed: never more than a quarter of a joint's maximum while jogging
        over = np.max(np.abs(qd) / (0.25 * lim.velocity))
        if over > 1.0:
            factor = min(factor, 1.0 / over)
        if self.reduced:
            v_tcp = float(np.linalg.norm((self.robot.jacobian(self.q, self.tool) @ qd)[:3]))
            if v_tcp > 0:
                factor = min(factor, 0.95 * T1_TCP_SPEED / v_tcp)
        if self.spec.frame != "joint":
            sigma = singularity_measure(self.robot, self.q, self.tool)
            if sigma <= SIGMA_STOP + 0.1 * (SIGMA_SLOW - SIGMA_STOP):   # slowed to 10 %: stop
                self.stop(f"jog {self.spec.describe(self.robot)} stopped near a singularity "
                          f"(smallest singular value {sigma:.3f}); jog a joint to move away from it",
                          alarms.JOG_SINGULARITY)
                return 0.0
            if sigma < SIGMA_SLOW:
                factor = min(factor, (sigma - SIGMA_STOP) / (SIGMA_SLOW - SIGMA_STOP))
            # look one stopping distance ahead: stop smoothly before a pose IK cannot reach
            ahead = self.speed * max(self.ramp.x, 0.05) * (self.ramp.stop_time() + 0.02) * 1.5
            try:
                self.robot.ik_nearest(self._advanced(ahead), self.q, tool=self.tool)
            except IKError as exc:
                code = alarms.JOG_JOINT_LIMIT if exc.reason == "joint_limit" else alarms.JOG_SINGULARITY
                self.stop(f"jog {self.spec.describe(self.robot)} stopped before {exc}", code)
                return 0.0
        # joint limits: stop while the remaining distance still allows it
        t_stop = self.ramp.stop_time() + 0.02
        for i in np.flatnonzero(np.abs(qd) > 1e-9):
            room = (lim.upper[i] - LIMIT_MARGIN - self.q[i]) if qd[i] > 0 else (self.q[i] - lim.lower[i] - LIMIT_MARGIN)
            if room <= abs(qd[i]) * max(self.ramp.x, 0.05) * t_stop:
                side = "upper" if qd[i] > 0 else "lower"
                bound = lim.upper[i] if qd[i] > 0 else lim.lower[i]
                self.stop(f"jog {self.spec.describe(self.robot)} stopped: {self.robot.joint_names[i]} is at "
                          f"its {side} limit ({math.degrees(bound):.1f} deg); jog the other way",
                          alarms.JOG_JOINT_LIMIT)
                return 0.0
        return max(factor, 0.0)

    def _check_start(self) -> None:
        lim = self.robot.limits
        qd = self._joint_velocity_unit()
        for i in np.flatnonzero(np.abs(qd) > 1e-9):
            room = (lim.upper[i] - LIMIT_MARGIN - self.q[i]) if qd[i] > 0 else (self.q[i] - lim.lower[i] - LIMIT_MARGIN)
            if room <= 1e-6:
                side = "upper" if qd[i] > 0 else "lower"
                raise JogError(f"jog {self.spec.describe(self.robot)}: {self.robot.joint_names[i]} is at its "
                               f"{side} limit; jog the other way")
        if self.spec.frame != "joint" and singularity_measure(self.robot, self.q, self.tool) <= SIGMA_STOP:
            raise JogError(f"jog {self.spec.describe(self.robot)}: the robot is at a singularity; "
                           "jog a joint to move away from it first")


def incremental_path(robot, spec: JogSpec, q: np.ndarray, step: float, period: float,
                     reduced: bool, tool: np.ndarray | None = None,
                     axes: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Joint samples of one incremental jog of ``step`` (mm or degrees as the pendant shows).

    Returns ``(t (N,), q (N, 6))`` sampled every ``period``; raises :class:`JogError` when the
    step would leave a joint's limits or cannot be solved (nothing moves then).
    """
    lim = robot.limits
    q = np.asarray(q, dtype=float)
    if not (isinstance(step, (int, float)) and math.isfinite(step) and 0.01 <= step <= 10.0):
        raise JogError(f"jog {spec.describe(robot)}: the step must be a finite 0.01..10 mm or deg, got {step!r}")
    if spec.frame == "joint":
        distance = math.radians(step)
        i = spec.axis
        v = lim.velocity[i] * JOINT_FRACTION * spec.speed
        prof = plan_scurve(distance, v, lim.acceleration[i], lim.jerk[i])
    else:
        distance = step * 1e-3 if spec.axis < 3 else math.radians(step)
        v = (LINEAR_SPEED if spec.axis < 3 else ANGULAR_SPEED) * spec.speed
        full = LINEAR_SPEED if spec.axis < 3 else ANGULAR_SPEED
        prof = plan_scurve(distance, v, CARTESIAN_RAMP[0] * full, CARTESIAN_RAMP[1] * full)
    n = max(2, int(math.ceil(prof.duration / period)) + 1)
    t = np.arange(n) * period
    s = prof.sample(np.minimum(t, prof.duration))[0]
    s[-1] = distance
    if spec.frame == "joint":
        qs = np.repeat(q[None], n, axis=0)
        qs[:, spec.axis] += spec.direction * s
        target = qs[-1]
        if not lim.within(target):
            j = spec.axis
            raise JogError(f"jog {spec.describe(robot)} by {step:g}: {robot.joint_names[j]} would leave its "
                           f"limits ({math.degrees(lim.lower[j]):.1f}..{math.degrees(lim.upper[j]):.1f} deg)")
    else:
        T0 = robot.fk(q, tool)
        twist = _unit_twist(spec, T0, axes)
        qs = np.empty((n, 6))
        q_prev = q
        for k in range(n):
            T = T0.copy()
            T[:3, 3] += twist[:3] * s[k]
            T[:3, :3] = _rotation(twist[3:] * s[k]) @ T0[:3, :3]
            try:
                q_prev = robot.ik_nearest(T, q_prev, tool=tool)
            except IKError as exc:
                raise JogError(f"jog {spec.describe(robot)} by {step:g}: {exc}") from exc
            qs[k] = q_prev
        if np.any(np.abs(np.diff(qs, axis=0)) > lim.velocity * period * 1.5):
            raise JogError(f"jog {spec.describe(robot)} by {step:g}: the step crosses a singularity or a "
                           "change of arm configuration; jog a joint instead")
    if reduced:
        v_tcp = np.linalg.norm(np.diff(robot.fk(qs, tool)[:, :3, 3], axis=0), axis=1) / period
        peak = float(v_tcp.max()) if len(v_tcp) else 0.0
        if peak > T1_TCP_SPEED:
            # slow the whole step uniformly (resample in time)
            scale = peak / (0.95 * T1_TCP_SPEED)
            t_new = np.arange(int(math.ceil(t[-1] * scale / period)) + 1) * period
            qs = np.stack([np.interp(t_new / scale, t, qs[:, j]) for j in range(6)], axis=1)
            t = t_new
    return t, qs
