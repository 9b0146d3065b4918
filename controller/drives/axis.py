"""The emulated drive's mechanics and servo loops: motor, gear and load under a P/PI cascade.

Per axis, in joint coordinates (SI):

- plant: rigid motor + gear + load, ``J = rotor_inertia * N**2 + load_inertia`` [kg m^2] at the
  joint, joint torque ``tau = J * dw/dt``; motor torque ``tau / N``, saturated at the peak torque;
- position loop: proportional, gain ``Kp = 2 pi f_position`` [1/s], plus velocity feed-forward
  ``k_ff`` of the interpolated target's slope;
- velocity loop: PI with bandwidth ``wv = 2 pi f_velocity``: ``tau = J (wv e_v + wv**2/4 int e_v)``.

Within one interpolation period the drive interpolates its target linearly (CSP). While no
torque saturates the loop is linear, so one period is one exact step of a 5-state system
``[q, w, z, r, dr]`` (position, velocity, integral, reference, reference slope) computed with a
matrix exponential once; a period in which a torque would exceed the peak is integrated in
sub-steps with the torque clipped and the integrator held (anti-windup).

Consequences a user sees: at constant joint speed ``v`` the following error settles at
``(1 - k_ff) v / Kp`` (:meth:`AxisParameters.steady_following_error`); during acceleration it grows
further, and a step in the target saturates the torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import expm

VELOCITY_FEEDFORWARD = 0.8  # assumed: share of the target's slope fed forward to the velocity loop
SUBSTEP = 2.0e-4            # [s] integration step of saturated periods

# The drives on the arm (the dynamics plant, :meth:`AxisParameters.on_arm`): commissioned as for
# a controller that sends each setpoint's torque as feed-forward (0x60B2), on an articulated arm
# with strain-wave gears. Figures and where they come from: docs/dynamics.md, "The drives' tuning".
#: 100 % velocity feed-forward: the drives' default when the controller feeds the torque forward
#: (Beckhoff AX5000 S-0-0296 "velocity feed forward gain", default 100 %; AX2000 GPFFV, default 1.0).
ARM_VELOCITY_FEEDFORWARD = 1.0
#: [rad/s] velocity-loop bandwidth at most 50 Hz (integral time 4 / wv = 13 ms) and
ARM_VELOCITY_BANDWIDTH = 2 * math.pi * 50.0
#: [1/s] position-loop gain at most 40 /s: Yaskawa's reference gains for machines of medium
#: rigidity (30-50 Hz, 30-50 /s, 10-40 ms); its row for harmonic gears and articulated robots
#: is softer still (10-20 Hz, 10-20 /s, 50-120 ms). The robot file's 100-150 Hz and 126-188 /s
#: are beyond its row for rigid direct drives (50-70 Hz, 50-70 /s): a motor on a rigid load,
#: which the inertia-only plant keeps.
ARM_POSITION_GAIN = 40.0


@dataclass(frozen=True)
class AxisParameters:
    """One axis's servo model in joint coordinates (SI)."""

    inertia: float          # J at the joint [kg m^2]
    gear_ratio: float       # motor turns per joint turn
    rated_torque: float     # motor [N m]
    peak_torque: float      # motor [N m]
    position_gain: float    # Kp [1/s]
    velocity_bandwidth: float  # wv [rad/s]
    feedforward: float = VELOCITY_FEEDFORWARD

    @classmethod
    def of_joint(cls, joint) -> "AxisParameters":
        """From a :class:`controller.robot.description.JointSpec` (its ``drive`` block)."""
        d = joint.drive
        n = joint.gear_ratio
        return cls(inertia=d.rotor_inertia * n * n + d.load_inertia, gear_ratio=n,
                   rated_torque=d.rated_torque, peak_torque=d.peak_torque,
                   position_gain=2 * math.pi * d.position_bandwidth,
                   velocity_bandwidth=2 * math.pi * d.velocity_bandwidth)

    def on_arm(self) -> "AxisParameters":
        """This axis's drive as tuned on the arm (the dynamics plant): 100 % velocity
        feed-forward, the loops no stiffer than :data:`ARM_VELOCITY_BANDWIDTH` and
        :data:`ARM_POSITION_GAIN` (the strain-wave gear's compliance limits them)."""
        return replace(self, feedforward=ARM_VELOCITY_FEEDFORWARD,
                       velocity_bandwidth=min(self.velocity_bandwidth, ARM_VELOCITY_BANDWIDTH),
                       position_gain=min(self.position_gain, ARM_POSITION_GAIN))

    @property
    def integral_gain(self) -> float:
        return self.velocity_bandwidth ** 2 / 4.0

    def steady_following_error(self, velocity: float) -> float:
        """Following error [rad] settled at a constant joint velocity [rad/s]."""
        return (1.0 - self.feedforward) * velocity / self.position_gain

    def matrix(self) -> np.ndarray:
        """(5, 5) continuous-time system of ``[q, w, z, r, dr]``."""
        kp, wv, ki, kff = self.position_gain, self.velocity_bandwidth, self.integral_gain, self.feedforward
        a = np.zeros((5, 5))
        a[0, 1] = 1.0
        # e_v = kp (r - q) + kff dr - w ; dw = wv e_v + ki z ; dz = e_v
        a[2] = [-kp, -1.0, 0.0, kp, kff]
        a[1] = wv * a[2]
        a[1, 2] += ki
        a[3, 4] = 1.0
        return a


def init_axes(bank, params) -> None:
    """The per-axis arrays every axis bank has: ``params`` as arrays (``J``, ``N``, ``peak``,
    ``kp``, ``wv``, ``ki``, ``kff``, the joint torque ``limit`` [N m]) and the state at rest
    (``q``, ``w``, ``z``, ``r``, ``torque``, ``saturated``)."""
    bank.params = tuple(params)
    n = bank.n = len(bank.params)
    bank.J = np.array([p.inertia for p in bank.params])
    bank.N = np.array([p.gear_ratio for p in bank.params])
    bank.peak = np.array([p.peak_torque for p in bank.params])
    bank.kp = np.array([p.position_gain for p in bank.params])
    bank.wv = np.array([p.velocity_bandwidth for p in bank.params])
    bank.ki = np.array([p.integral_gain for p in bank.params])
    bank.kff = np.array([p.feedforward for p in bank.params])
    bank.limit = bank.peak * bank.N   # joint torque limit [N m]
    bank.q = np.zeros(n)
    bank.w = np.zeros(n)
    bank.z = np.zeros(n)
    bank.r = np.zeros(n)
    bank.torque = np.zeros(n)
    bank.saturated = np.zeros(n, dtype=bool)


class AxisBank:
    """N axes stepped together one interpolation period at a time.

    Parameters
    ----------
    params : sequence of AxisParameters, length N
    period : float
        Interpolation period [s].

    Attributes
    ----------
    q, w : ndarray (N,)
        Joint position [rad] and velocity [rad/s].
    torque : ndarray (N,)
        Motor torque [N m], the mean over the last period (inertial: ``J dw/dt / N``).
    saturated : ndarray of bool (N,)
        The torque hit its peak during the last period.
    """

    def __init__(self, params, period: float):
        init_axes(self, params)
        self.set_period(period)

    def set_period(self, period: float) -> None:
        if not period > 0:
            raise ValueError(f"period must be positive, got {period}")
        self.period = float(period)
        rows = []
        for p in self.params:
            phi = expm(p.matrix() * period)
            torque = p.inertia * p.velocity_bandwidth * p.matrix()[2]  # J wv e_v ...
            torque[2] += p.inertia * p.integral_gain                   # ... + J ki z
            # q, w, z and the joint torque at the end of the period, the torque at its start
            rows.append(np.vstack([phi[:3], torque @ phi, torque]))
        self._m = np.stack(rows)   # (N, 5, 5), applied to [q, w, z, r0, dr]
        self._last = None          # the last step's inputs and outputs (see step)

    def reset(self, q: np.ndarray) -> None:
        """Stand still at ``q`` (N,) [rad]; the reference follows (no jump when powered)."""
        self.q = np.array(q, dtype=float)
        self.w[:] = 0.0
        self.z[:] = 0.0
        self.r = self.q.copy()
        self.torque[:] = 0.0
        self.saturated[:] = False

    def step(self, target: np.ndarray, powered: np.ndarray, blocked: np.ndarray | None = None,
             torque: np.ndarray | None = None) -> None:
        """Advance one period towards ``target`` (N,) [rad].

        Axes not ``powered`` (N,) bool stand still with their brake closed and follow no target;
        ``blocked`` (N,) bool axes are held mechanically (a collision): the loops push with
        peak torque and the position does not move. ``torque`` (N,) [N m at the joint, NaN for
        position-controlled axes]: those axes are torque controlled (cyclic synchronous torque):
        the torque, clipped at the peak, accelerates the inertia directly, and the position
        loop's reference follows the axis (no jump when it takes over again).
        """
        if not np.count_nonzero(powered):   # (ndarray.any() costs three times as much)
            # servo off: every axis stands with its brake closed (the common idle case, cheaply)
            self.w[:] = 0.0
            self.z[:] = 0.0
            self.r = self.q.copy()
            self.torque[:] = 0.0
            self.saturated[:] = False
            return
        target = np.asarray(target, dtype=float)
        # A step is a pure function of the state and the inputs, and an axis standing at its
        # target reaches a fixed point (bit for bit) within about fifty periods: the same
        # inputs as the last step give its outputs again, without the arithmetic.
        inputs = b"".join((self.q.tobytes(), self.w.tobytes(), self.z.tobytes(), self.r.tobytes(),
                           target.tobytes(), powered.tobytes(), b"" if blocked is None else blocked.tobytes(),
                           b"" if torque is None else np.asarray(torque, dtype=float).tobytes()))
        last = self._last
        if last is not None and last[0] == inputs:
            self.q, self.w, self.z, self.r, self.torque, self.saturated = (a.copy() for a in last[1])
            return
        self._step(target, powered, blocked, torque)
        self._last = (inputs, tuple(a.copy() for a in (self.q, self.w, self.z, self.r, self.torque,
                                                       self.saturated)))

    def _step(self, target: np.ndarray, powered: np.ndarray, blocked: np.ndarray | None,
              torque: np.ndarray | None) -> None:
        dr = (target - self.r) / self.period
        state = np.empty((self.n, 5))
        state[:, 0], state[:, 1], state[:, 2], state[:, 3], state[:, 4] = self.q, self.w, self.z, self.r, dr
        out = np.matmul(self._m, state[:, :, None])[:, :, 0]
        q, w, z, tau = out[:, 0], out[:, 1], out[:, 2], out[:, 3]
        limit = self.limit
        over = powered & ((np.abs(tau) > limit) | (np.abs(out[:, 4]) > limit))
        saturated = over
        if np.count_nonzero(over):
            saturated = over.copy()
            for i in np.flatnonzero(over):
                q[i], w[i], z[i], tau[i], saturated[i] = self._substeps(i, target[i], dr[i])
        tau = self.J * (w - self.w) / self.period   # the period's mean torque, as drives filter it
        if np.count_nonzero(powered) < self.n:
            off = ~powered
            q[off], w[off], z[off], tau[off] = self.q[off], 0.0, 0.0, 0.0
            target = np.where(off, self.q, target)
        if blocked is not None and np.count_nonzero(blocked):
            b = blocked & powered
            q[b], w[b] = self.q[b], 0.0
            tau[b] = np.sign(target[b] - self.q[b]) * limit[b]
            saturated = saturated | b
        if torque is not None:
            t = ~np.isnan(torque) & powered
            if blocked is not None:
                t &= ~blocked
            if np.count_nonzero(t):
                applied = np.clip(torque[t], -limit[t], limit[t])
                w1 = self.w[t] + applied / self.J[t] * self.period
                q[t] = self.q[t] + 0.5 * (self.w[t] + w1) * self.period
                w[t], z[t], tau[t] = w1, 0.0, applied
                target = np.where(t, q, target)
                saturated = saturated | (t & (np.abs(np.nan_to_num(torque)) > limit))
        self.q, self.w, self.z, self.r = q, w, z, target
        self.torque = tau / self.N
        self.saturated = saturated

    def _substeps(self, i: int, target: float, dr: float):
        """One saturated period of axis ``i``: Euler sub-steps, torque clipped, integrator held."""
        steps = max(1, math.ceil(self.period / SUBSTEP))
        dt = self.period / steps
        q, w, z, r = float(self.q[i]), float(self.w[i]), float(self.z[i]), float(self.r[i])
        J, kp, wv, ki, kff = self.J[i], self.kp[i], self.wv[i], self.ki[i], self.kff[i]
        limit = self.peak[i] * self.N[i]
        hit = False
        tau = 0.0
        for k in range(1, steps + 1):
            ref = r + dr * k * dt
            ev = kp * (ref - q) + kff * dr - w
            tau = J * (wv * ev + ki * z)
            if abs(tau) > limit:
                tau = math.copysign(limit, tau)
                hit = True
            else:
                z += ev * dt
            w += tau / J * dt
            q += w * dt
        return q, w, z, tau, hit
