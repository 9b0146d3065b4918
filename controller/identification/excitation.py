"""The excitation path of load identification: axes 3, 5 and 6 swinging in a safe pose.

What the torques of the moving wrist tell about a payload: joint 6's origin lies on the axes of
joints 5 and 6 (a spherical wrist), so their torques see the payload's *first moment* about the
wrist centre (mass times centre of gravity) and its inertia, never its mass alone; joint 3's
axis is a forearm away, so its torque adds the mass. The path therefore swings joints 5 and 6
through large angles (the centre of gravity's direction seen from every side, accelerations for
the inertia) and joint 3 through a smaller one; joints 1, 2 and 4 stand (the vendors' routines
move the wrist axes and, for the mass, one main axis: ABB LoadIdentify axes 3, 5, 6; KUKA's load
data determination axes 3 to 6, with the arm in a pose that keeps the load clear of the arm).

Each moving axis follows a sum of two sines of whole periods over the path, windowed by
``sin^2(pi t / T)``: it starts and ends at rest in the pose, with zero velocity and zero
acceleration, and the axes' motions are independent of one another (different frequencies).
The amplitudes are scaled down where needed so that no axis goes beyond
:data:`SPEED_SHARE` of its velocity limit, :data:`ACCELERATION_SHARE` of its acceleration
limit, or its position limits less :data:`LIMIT_MARGIN`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: [s] the excitation's length (assumed: long enough to average the torque noise, short enough
#: for an operator to wait; ABB's LoadIdentify takes minutes, with slow moves).
DURATION = 6.0
#: The share of each axis's velocity and acceleration limits the path may use (assumed).
SPEED_SHARE = 0.5
ACCELERATION_SHARE = 0.25
#: [rad] kept from each software limit.
LIMIT_MARGIN = math.radians(5.0)
#: The safe pose's joints [deg]: the upper arm upright, the forearm level, the wrist bent 60 deg,
#: so that the flange points forwards and down, clear of the arm and above the base's floor
#: (assumed for this arm class; ``pose`` overrides it).
SAFE_POSE_DEG = (0.0, 0.0, 0.0, 0.0, 60.0, 0.0)
#: Per moving axis (0-based): the amplitude [deg] asked for and the whole periods of its two
#: sines over the path.
SWINGS = {2: (12.0, (1, 2)), 4: (45.0, (2, 3)), 5: (150.0, (1, 2))}


@dataclass(frozen=True)
class ExcitationPath:
    """The joint setpoints of one identification run.

    Attributes
    ----------
    pose : ndarray (6,)
        The safe pose [rad] the path starts and ends in.
    q : ndarray (N, 6)
        One setpoint per interpolation period [rad], ``q[0]`` one period after the start.
    period : float
        [s].
    axes : tuple of int
        The moving axes, 1-based.
    """

    pose: np.ndarray
    q: np.ndarray
    period: float
    axes: tuple[int, ...]

    @property
    def duration(self) -> float:
        return len(self.q) * self.period


def excitation_path(robot, period: float, pose=None, duration: float = DURATION) -> ExcitationPath:
    """The excitation path for ``robot`` (see the module docstring).

    Parameters
    ----------
    robot : RobotModel
    period : float
        Interpolation period [s], 1 to 16 ms.
    pose : array (6,), optional
        The safe pose [rad]; :data:`SAFE_POSE_DEG` by default.
    duration : float
        [s], 2 to 60.

    Raises
    ------
    ValueError
        A pose outside the joint limits (naming the axis), too close to a limit for the swing,
        or a period or duration out of range.
    """
    if not (math.isfinite(period) and 0.001 - 1e-12 <= period <= 0.016 + 1e-12):
        raise ValueError(f"period must be 1 to 16 ms, got {period!r} s")
    if not (math.isfinite(duration) and 2.0 <= duration <= 60.0):
        raise ValueError(f"duration must be 2 to 60 s, got {duration!r}")
    limits = robot.limits
    q0 = np.radians(SAFE_POSE_DEG) if pose is None else np.asarray(pose, dtype=float).reshape(-1)
    if q0.shape != (6,) or not np.all(np.isfinite(q0)):
        raise ValueError(f"the pose must be 6 finite joint angles [rad], got {pose!r}")
    for i in range(6):
        if not limits.lower[i] + LIMIT_MARGIN <= q0[i] <= limits.upper[i] - LIMIT_MARGIN:
            raise ValueError(f"the pose's axis {i + 1} ({robot.joints[i].name}) at {math.degrees(q0[i]):.1f} deg "
                             f"is within {math.degrees(LIMIT_MARGIN):g} deg of a limit or beyond it: "
                             "choose a pose inside the limits")
    n = max(2, round(duration / period))
    T = n * period
    t = np.arange(1, n + 1) * period
    window = np.sin(np.pi * t / T) ** 2
    q = np.repeat(q0[None, :], n, axis=0)
    for i, (amplitude, harmonics) in SWINGS.items():
        shape = sum(np.sin(2.0 * np.pi * k * t / T) for k in harmonics) * window
        shape /= np.max(np.abs(shape))
        room = min(q0[i] - limits.lower[i], limits.upper[i] - q0[i]) - LIMIT_MARGIN
        a = min(math.radians(amplitude), room)
        v = np.max(np.abs(np.gradient(shape, period)))
        acc = np.max(np.abs(np.gradient(np.gradient(shape, period), period)))
        a = min(a, SPEED_SHARE * limits.velocity[i] / v, ACCELERATION_SHARE * limits.acceleration[i] / acc)
        if a < math.radians(2.0):
            raise ValueError(f"axis {i + 1} ({robot.joints[i].name}) has no room to swing in this pose "
                             f"({math.degrees(room):.1f} deg to its nearest limit): choose a pose further "
                             "from the limits")
        q[:, i] += a * shape
    return ExcitationPath(pose=q0, q=q, period=float(period), axes=tuple(i + 1 for i in sorted(SWINGS)))
