"""One load identification run: to the safe pose, the excitation path, the fit.

:class:`LoadIdentification` is the routine as the cyclic task sees it: a fixed sequence of
joint setpoints (a joint move from where the arm stands to the safe pose, a short settle, the
excitation path, a settle), and per period the drives' feedback it records while the excitation
runs. The cabinet's kernel runs it like any other motion (supervised, stoppable);
:func:`identify_on_master` runs it on a bare master in lockstep (tests, benchmarks).
"""

from __future__ import annotations

import math

import numpy as np

from controller.identification.excitation import DURATION, ExcitationPath, excitation_path
from controller.identification.fit import IdentificationError, LoadEstimate, fit_load
from controller.robot.dynamics import ArmDynamics

#: The share of each joint's velocity and acceleration limits the move to the pose uses.
APPROACH_SHARE = 0.25
#: [s] standing in the pose before the excitation (the drives' loops settle) and after it.
SETTLE_TIME = 0.2


def joint_move(q_from: np.ndarray, q_to: np.ndarray, robot, period: float) -> np.ndarray:
    """A quintic joint move (rest to rest) from ``q_from`` to ``q_to`` (6,) [rad] at
    :data:`APPROACH_SHARE` of the joints' limits: setpoints (M, 6), the last one ``q_to``."""
    d = np.abs(np.asarray(q_to, float) - np.asarray(q_from, float))
    lim = robot.limits
    # a quintic's peak velocity is 1.875 d / T, its peak acceleration 5.77 d / T^2
    T = max(0.5, float(np.max(1.875 * d / (APPROACH_SHARE * lim.velocity))),
            float(np.max(np.sqrt(5.774 * d / (APPROACH_SHARE * lim.acceleration)))))
    n = max(1, math.ceil(T / period))
    s = np.arange(1, n + 1) / n
    blend = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    return q_from + blend[:, None] * (np.asarray(q_to, float) - q_from)[None, :]


class LoadIdentification:
    """The setpoints of one identification run and what the drives report during it.

    Parameters
    ----------
    robot : RobotModel
    period : float
        Interpolation period [s].
    q_start : array (6,)
        Where the arm stands [rad].
    pose : array (6,), optional
        The safe pose (default :data:`~controller.identification.excitation.SAFE_POSE_DEG`).
    duration : float
        The excitation's length [s].

    Attributes
    ----------
    setpoints : ndarray (M, 6)
        Every period's setpoint [rad], in order.
    path : ExcitationPath
    """

    def __init__(self, robot, period: float, q_start, pose=None, duration: float = DURATION):
        self.robot = robot
        self.period = float(period)
        self.path: ExcitationPath = excitation_path(robot, period, pose, duration)
        q_start = np.asarray(q_start, dtype=float)
        approach = joint_move(q_start, self.path.pose, robot, period)
        settle = np.repeat(self.path.pose[None, :], max(1, round(SETTLE_TIME / period)), axis=0)
        self.setpoints = np.vstack([approach, settle, self.path.q, settle])
        #: index of the first and one past the last setpoint whose feedback is recorded
        self.first = len(approach) + len(settle) - 1
        self.last = self.first + len(self.path.q) + 2
        self._q = np.full((self.last - self.first, 6), np.nan)
        self._tau = np.full_like(self._q, np.nan)
        self._gear = np.array([j.gear_ratio for j in robot.joints])

    def __len__(self) -> int:
        return len(self.setpoints)

    def take(self, index: int, position: np.ndarray, motor_torque: np.ndarray) -> None:
        """The drives' feedback after setpoint ``index`` was sent: actual positions (6,) [rad]
        and the motor torques they report (6,) [N m at the motor]."""
        if self.first <= index < self.last:
            self._q[index - self.first] = position
            self._tau[index - self.first] = np.asarray(motor_torque, dtype=float) * self._gear

    @property
    def complete(self) -> bool:
        return bool(np.all(np.isfinite(self._q)) and np.all(np.isfinite(self._tau)))

    def result(self) -> LoadEstimate:
        """Fit the recording (see :func:`~controller.identification.fit.fit_load`); raises
        IdentificationError when the run did not record every period (it was stopped)."""
        if not self.complete:
            raise IdentificationError("the identification run did not complete: nothing was identified")
        return fit_load(ArmDynamics.of_robot(self.robot), self._q, self._tau, self.period)


def identify_on_master(master, robot, duration: float = DURATION, pose=None) -> LoadEstimate:
    """Run the routine on an enabled lockstep master with the controller's torque feed-forward
    of an empty flange, and fit; the arm ends standing in the safe pose."""
    from controller.robot.feedforward import SetpointTorque

    q0 = master.feedback.position.copy()
    run = LoadIdentification(robot, master.period, q0, pose, duration)
    model = SetpointTorque(robot, master.period)
    model.reset(q0)
    for k, q in enumerate(run.setpoints):
        model.torque(q)
        fb = master.cycle(q, model.offset)
        run.take(k, fb.position, fb.torque)
    return run.result()
