"""The model torque of a stream of setpoints: the controller's torque feed-forward.

Each interpolation period the controller sends the drives a position setpoint ``q_k``; a CSP
drive moves its reference linearly from ``q_{k-1}`` to ``q_k`` over the period. The torque the
arm needs for that is the inverse dynamics of the commanded motion with the active payload,
plus the model's friction: :class:`SetpointTorque` computes it from the setpoints themselves
(finite differences, no look-ahead) at the middle of the period,

    q = (q_k + q_{k-1}) / 2,   qd = (q_k - q_{k-1}) / T,   qdd = (q_k - 2 q_{k-1} + q_{k-2}) / T^2,

and the kernel sends it as CiA 402's torque offset 0x60B2. The same number is what collision
supervision compares the drives' measured torque with.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from controller.robot.dynamics import NO_PAYLOAD, SMOOTHING_VELOCITY, ArmDynamics, Payload


class SetpointTorque:
    """Model joint torques [N m] of successive setpoints (see the module docstring).

    Parameters
    ----------
    robot : RobotModel
    period : float
        Interpolation period [s].
    payload : Payload
        What the controller believes is on the flange (a program's LOAD).
    friction : bool
        Add the model's friction (viscous, Coulomb, gear efficiency).
    """

    def __init__(self, robot, period: float, payload: Payload = NO_PAYLOAD, friction: bool = True):
        if not period > 0:
            raise ValueError(f"period must be positive, got {period}")
        self.period = float(period)
        self.friction = friction
        self._base = ArmDynamics.of_robot(robot)
        self.dynamics = self._base.with_payload(payload)
        self._slack = 1.0 - self._base.efficiency
        self._inv_vs = 1.0 / SMOOTHING_VELOCITY
        self._history: list[np.ndarray] = []
        self.velocity = np.zeros(6)
        self.acceleration = np.zeros(6)

    @property
    def payload(self) -> Payload:
        return self.dynamics.payload

    def set_payload(self, payload: Payload) -> None:
        if not payload.same(self.dynamics.payload):
            self.dynamics = self._base.with_payload(payload)

    def reset(self, q: np.ndarray) -> None:
        """Stand still at ``q`` (6,) [rad] (after enabling, or a jump of the setpoint)."""
        q = np.array(q, dtype=float)
        self._history = [q, q]

    def torque(self, q: np.ndarray) -> np.ndarray:
        """The model torque (6,) [N m at the joints] for the period ending at setpoint ``q`` (6,) [rad]."""
        q = np.asarray(q, dtype=float)
        if not self._history:
            self.reset(q)
        q1, q2 = self._history
        T = self.period
        self.velocity = (q - q1) / T
        self.acceleration = (q - 2.0 * q1 + q2) / (T * T)
        d = self.dynamics
        tau = pin.rnea(d.model, d.data, 0.5 * (q + q1), self.velocity, self.acceleration)
        if self.friction:   # friction_torque's formula, inline: this runs every cycle
            v = self.velocity
            tau = tau + d.viscous * v + (d.coulomb + self._slack * np.abs(tau)) * np.tanh(v * self._inv_vs)
        self._history = [q.copy(), q1]
        return tau
