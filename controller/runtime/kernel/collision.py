"""Collision detection: each axis's measured torque against the model's (motion supervision).

As ABB's motion supervision and KUKA's collision detection do, the kernel compares every cycle
the joint torque the drives report (0x6077, through the gear) with the torque the model says
the motion needs (:class:`~controller.robot.feedforward.SetpointTorque`: inverse dynamics of the
commanded motion with the run's LOAD, and friction at the velocity the drives report). The
residual, averaged over :data:`FILTER_PERIODS` cycles (one-cycle spikes are no collision),
beyond an axis's threshold is a collision: an alarm naming the axis, and a stop.

The threshold of axis ``i`` is ``THRESHOLD_SHARE[i] * peak joint torque * sensitivity_i / 100``
plus :data:`DYNAMIC_SHARE` of the model torque's change over the filter window (raised during
known high-dynamics phases, where the model's finite differences lag). ``sensitivity_i`` is in
% like the vendors' (100 % the default, lower is more sensitive; 0 switches the axis's
supervision off), tuned per axis: the cabinet's setting (``set_collision_sensitivity``) and,
while a program section asks for another (``SUPERVISION(...)``: ABB ``MotionSup \\TuneValue``,
FANUC ``COL GUARD ADJUST``), the section's.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from controller.robot.sensitivity import MAX_SENSITIVITY, sensitivities  # noqa: F401  (re-exported)

#: Cycles the residual is averaged over (12 ms at 4 ms: a 50 N push is seen within 50 ms).
FILTER_PERIODS = 3
#: Per axis, the residual that counts as a collision at 100 % sensitivity, as a share of the
#: joint's peak torque (assumed: above what the model's lag and the drives' torque noise give
#: on the shipped programs at 100 % override, see docs/dynamics.md).
THRESHOLD_SHARE = np.array([0.05, 0.05, 0.05, 0.05, 0.05, 0.05])
#: Extra threshold as a share of how much the model torque changed over the filter window.
DYNAMIC_SHARE = 0.5


@dataclass(frozen=True)
class Collision:
    """The axis (1-based) whose residual [N m] went beyond its threshold [N m] at its
    sensitivity [%]."""

    axis: int
    residual: float
    threshold: float
    sensitivity: float = 100.0


class CollisionMonitor:
    """Residual supervision of six axes (see the module docstring).

    Parameters
    ----------
    robot : RobotModel
    sensitivity : float or sequence of 6 floats
        The cabinet's setting [%], 0 (off) to :data:`MAX_SENSITIVITY`.
    """

    def __init__(self, robot, sensitivity=100.0):
        self.peak = np.array([j.drive.peak_torque * j.gear_ratio for j in robot.joints])
        self.base = np.full(len(self.peak), 100.0)
        #: (6,) [%] a program section's setting, or None (the cabinet's applies)
        self.section: np.ndarray | None = None
        self.set_sensitivity(sensitivity)
        self._residuals: deque[np.ndarray] = deque(maxlen=FILTER_PERIODS)
        self._models: deque[np.ndarray] = deque(maxlen=FILTER_PERIODS + 1)
        #: Per axis, the largest filtered residual seen as a share of its threshold (a "level").
        self.peak_level = np.zeros(len(self.peak))
        #: (6,) [N m] each axis's whole threshold in the last cycle (static and dynamic parts)
        self.limit = self.thresholds.copy()
        # At rest the inputs repeat bit for bit: once both windows hold nothing but the same
        # inputs, a check of them again finds what the last one found (no collision)
        self._inputs: bytes | None = None
        self._repeats = 0           # checks in a row, the last included, with those inputs
        self._quiet = False         # the last check found no collision
        self._share_peak = (THRESHOLD_SHARE * self.peak).tolist()

    def set_sensitivity(self, percent) -> None:
        """The cabinet's setting: one value for every axis or six [%]; raises ValueError."""
        self.base = np.array(sensitivities(percent))

    def set_section(self, percent) -> None:
        """A program section's setting (six values [%]), or None to return to the cabinet's."""
        self.section = None if percent is None else np.array(sensitivities(percent))

    @property
    def sensitivity(self) -> np.ndarray:
        """(6,) [%] in force: the section's, else the cabinet's."""
        return self.base if self.section is None else self.section

    def reset(self) -> None:
        """Forget the filter's history (the drives were off, or a stop)."""
        self._residuals.clear()
        self._models.clear()
        self._inputs, self._repeats = None, 0

    @property
    def thresholds(self) -> np.ndarray:
        """(6,) [N m] the static part of each axis's threshold (0: off)."""
        return THRESHOLD_SHARE * self.peak * self.sensitivity / 100.0

    def check(self, measured: np.ndarray, model: np.ndarray) -> Collision | None:
        """One cycle: ``measured`` and ``model`` joint torques (6,) [N m]; the first axis beyond
        its threshold, or None."""
        sens = self.sensitivity
        if not np.count_nonzero(sens):     # (ndarray.any() costs several times as much)
            return None
        measured = np.asarray(measured, dtype=float)
        model = np.asarray(model, dtype=float)
        inputs = measured.tobytes() + model.tobytes() + sens.tobytes()
        if inputs == self._inputs:
            if self._quiet and self._repeats > FILTER_PERIODS:
                return None         # both windows full of these inputs: the same finding
            self._repeats += 1
        else:
            self._inputs, self._repeats = inputs, 1
        hit = self._check(measured, model, sens)
        self._quiet = hit is None
        return hit

    def _check(self, measured: np.ndarray, model: np.ndarray, sens: np.ndarray) -> Collision | None:
        # six numbers a window: Python floats, in numpy's order of operations (the same bits),
        # each axis in one pass
        mo = model.tolist()
        self._residuals.append([a - b for a, b in zip(measured.tolist(), mo)])
        self._models.append(mo)
        count = len(self._residuals)
        if count < FILTER_PERIODS:
            return None
        residual, limit, level = [], [], []
        raised = False
        for column, models, sp, percent, peak in zip(zip(*self._residuals), zip(*self._models), self._share_peak,
                                                      sens.tolist(), self.peak_level.tolist()):
            total = column[0]
            for x in column[1:]:
                total += x
            r = total / count
            k = percent / 100.0
            lim = sp * k + DYNAMIC_SHARE * (max(models) - min(models)) * k
            x = abs(r) / lim if k > 0.0 else 0.0
            residual.append(r)
            limit.append(lim)
            level.append(x)
            raised = raised or x > peak
        self.limit = np.array(limit)
        if raised:
            self.peak_level = np.array([x if x > p else p for x, p in zip(level, self.peak_level.tolist())])
        worst = max(range(len(level)), key=level.__getitem__)
        if level[worst] > 1.0:
            return Collision(worst + 1, residual[worst], limit[worst], float(sens[worst]))
        return None
