"""The model torque of a stream of setpoints: the controller's torque feed-forward.

Each interpolation period the controller sends the drives a position setpoint ``q_k``; a CSP
drive moves its reference linearly from ``q_{k-1}`` to ``q_k`` over the period. The torque the
arm needs for that is the inverse dynamics of the commanded motion with the active payload,
plus the model's friction: :class:`SetpointTorque` computes it from the setpoints themselves
(finite differences, no look-ahead) at the middle of the period,

    q = (q_k + q_{k-1}) / 2,   qd = (q_k - q_{k-1}) / T,   qdd = (q_k - 2 q_{k-1} + q_{k-2}) / T^2,

and the kernel sends it as CiA 402's torque offset 0x60B2. The same number is what collision
supervision compares the drives' measured torque with.

A change of the payload while the drives are enabled (a LOAD, ``set_load``) changes the model
at once (:meth:`SetpointTorque.torque`, what supervision compares with) but reaches the torque
sent (:attr:`SetpointTorque.offset`) over :data:`LOAD_BLEND_TIME`: the drives' velocity-loop
integrators already carry whatever load hangs on the flange, and a step of the offset would
kick the arm by the whole payload's torque until they unwound it (on the dynamics plant, with
a 4 kg LOAD right after servo on: 0.03 deg on J3, 0.24 mm of path at the start of pick_place).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from controller.robot.dynamics import NO_PAYLOAD, SMOOTHING_VELOCITY, ArmDynamics, Payload

#: [s] a payload changed while the drives are enabled reaches the torque offset over this time:
#: slow against the drives' integral time (13 ms), so their integrators hand the load over to
#: the feed-forward without a kick (assumed).
LOAD_BLEND_TIME = 0.5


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
        self._blend_steps = max(1, round(LOAD_BLEND_TIME / self.period))
        self._previous: ArmDynamics | None = None   # the model being blended out
        self._blend_left = 0
        #: standing still: (model, setpoint bytes, velocity, acceleration, rigid, torque) of
        #: the last period, which a period standing at the same setpoint gives again
        self._rest: tuple | None = None
        self._supervised: tuple | None = None    # (model, inputs, torque) of the last supervised()
        self.velocity = np.zeros(6)
        self.acceleration = np.zeros(6)
        #: (6,) [N m] the rigid-body part (no friction) of the last :meth:`torque`
        self.rigid = np.zeros(6)
        #: (6,) [N m at the joints] the torque to send as the drives' offset for the last
        #: setpoint: the model torque, blended from the previous payload's after a change
        self.offset = np.zeros(6)

    @property
    def payload(self) -> Payload:
        return self.dynamics.payload

    def set_payload(self, payload: Payload) -> None:
        """Model ``payload`` from the next setpoint on; while setpoints stream (since the last
        :meth:`reset`), the offset follows over :data:`LOAD_BLEND_TIME`."""
        if payload.same(self.dynamics.payload):
            return
        if self._history:
            if self._previous is None:
                self._previous = self.dynamics
            self._blend_left = self._blend_steps
        self.dynamics = self._base.with_payload(payload)

    @property
    def blending(self) -> bool:
        """The offset is still on its way from the previous payload's torque."""
        return self._previous is not None

    def reset(self, q: np.ndarray) -> None:
        """Stand still at ``q`` (6,) [rad] (after enabling, or a jump of the setpoint); a blend
        in progress ends (with the drives off no integrator carries anything)."""
        q = np.array(q, dtype=float)
        self._history = [q, q]
        self._previous = None
        self._blend_left = 0

    def torque(self, q: np.ndarray) -> np.ndarray:
        """The model torque (6,) [N m at the joints] for the period ending at setpoint ``q`` (6,) [rad]."""
        q = np.asarray(q, dtype=float)
        if not self._history:
            self.reset(q)
        q1, q2 = self._history
        rest = self._rest
        if (rest is not None and self._previous is None and rest[0] is self.dynamics
                and rest[1] == q.tobytes() == q1.tobytes() == q2.tobytes()):
            # standing (the same setpoint three periods in a row, the same model): the torque
            # of the last period again, with no velocity and no acceleration
            _, _, self.velocity, self.acceleration, self.rigid, tau = (
                x.copy() if isinstance(x, np.ndarray) else x for x in rest)
            self.offset = tau
            self._history = [q.copy(), q1]
            return tau
        T = self.period
        self.velocity = (q - q1) / T
        self.acceleration = (q - 2.0 * q1 + q2) / (T * T)
        mid = 0.5 * (q + q1)
        tau = self._model_torque(self.dynamics, mid)
        if self._previous is not None:
            self._blend_left -= 1
            share = self._blend_left / self._blend_steps        # of the previous payload's
            rigid = self.rigid
            old = self._model_torque(self._previous, mid)
            self.rigid = rigid                                    # (the model's, not the old one's)
            self.offset = tau + share * (old - tau)
            if self._blend_left <= 0:
                self._previous = None
        else:
            self.offset = tau
        standing = q.tobytes() == q1.tobytes() == q2.tobytes()
        self._rest = ((self.dynamics, q.tobytes(), self.velocity.copy(), self.acceleration.copy(),
                       self.rigid.copy(), tau.copy()) if standing and self._previous is None else None)
        self._history = [q.copy(), q1]
        return tau

    def _model_torque(self, d: ArmDynamics, q_mid: np.ndarray) -> np.ndarray:
        tau = self.rigid = pin.rnea(d.model, d.data, q_mid, self.velocity, self.acceleration)
        if self.friction:
            tau = tau + self._friction(d, tau, self.velocity)
        return tau

    def _friction(self, d: ArmDynamics, rigid: np.ndarray, v: np.ndarray) -> np.ndarray:
        """friction_torque's formula, inline: this runs every cycle."""
        return d.viscous * v + (d.coulomb + self._slack * np.abs(rigid)) * np.tanh(v * self._inv_vs)

    def supervised(self, velocity: np.ndarray) -> np.ndarray:
        """What collision supervision compares the drives' torque with (6,) [N m]: the last
        setpoint's rigid-body torque (with the active payload) plus the friction at the joint
        ``velocity`` (6,) [rad/s] the drives report. The arm's friction changes sign with its
        actual velocity, the commanded one's a few milliseconds earlier or later: with the
        commanded velocity every reversal would leave a residual of the whole Coulomb and
        gear-loss friction."""
        if not self.friction:
            return self.rigid
        velocity = np.asarray(velocity, dtype=float)
        key = velocity.tobytes() + self.rigid.tobytes()
        last = self._supervised
        if last is not None and last[0] is self.dynamics and last[1] == key:
            return last[2].copy()         # (at rest: the same velocity and model, every cycle)
        tau = self.rigid + self._friction(self.dynamics, self.rigid, velocity)
        self._supervised = (self.dynamics, key, tau.copy())
        return tau
