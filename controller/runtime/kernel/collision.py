"""Collision detection: each axis's measured torque against the model's (motion supervision).

As ABB's motion supervision and KUKA's collision detection do, the kernel compares every cycle
the joint torque the drives report (0x6077, through the gear) with the torque the model says
the commanded motion needs (:class:`~controller.robot.feedforward.SetpointTorque`: inverse
dynamics with the run's LOAD, and friction). The residual, averaged over :data:`FILTER_PERIODS`
cycles (one-cycle spikes such as friction changing sign are no collision), beyond an axis's
threshold is a collision: an alarm naming the axis, and a stop.

The threshold of axis ``i`` is ``THRESHOLD_SHARE[i] * peak joint torque * sensitivity / 100``
plus :data:`DYNAMIC_SHARE` of the model torque's change over the filter window (raised during
known high-dynamics phases, where the model's finite differences lag); ``sensitivity`` is in %
like the vendors' (100 % the default, lower is more sensitive; 0 switches supervision off).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

#: Cycles the residual is averaged over (12 ms at 4 ms: a 50 N push is seen within 50 ms).
FILTER_PERIODS = 3
#: Per axis, the residual that counts as a collision at 100 % sensitivity, as a share of the
#: joint's peak torque (assumed: above what friction's sign changes and the model's lag give
#: on the shipped programs at 100 % override, see docs/dynamics.md).
THRESHOLD_SHARE = np.array([0.05, 0.05, 0.05, 0.05, 0.05, 0.05])
#: Extra threshold as a share of how much the model torque changed over the filter window.
DYNAMIC_SHARE = 0.5
MAX_SENSITIVITY = 500.0


@dataclass(frozen=True)
class Collision:
    """The axis (1-based) whose residual [N m] went beyond its threshold [N m]."""

    axis: int
    residual: float
    threshold: float


class CollisionMonitor:
    """Residual supervision of six axes (see the module docstring).

    Parameters
    ----------
    robot : RobotModel
    sensitivity : float
        [%], 0 (off) to :data:`MAX_SENSITIVITY`.
    """

    def __init__(self, robot, sensitivity: float = 100.0):
        self.peak = np.array([j.drive.peak_torque * j.gear_ratio for j in robot.joints])
        self.sensitivity = 100.0
        self.set_sensitivity(sensitivity)
        self._residuals: deque[np.ndarray] = deque(maxlen=FILTER_PERIODS)
        self._models: deque[np.ndarray] = deque(maxlen=FILTER_PERIODS + 1)
        #: Per axis, the largest filtered residual seen as a share of its threshold (a "level").
        self.peak_level = np.zeros(len(self.peak))

    def set_sensitivity(self, percent: float) -> None:
        percent = float(percent)
        if not 0.0 <= percent <= MAX_SENSITIVITY:
            raise ValueError(f"collision sensitivity must be 0 to {MAX_SENSITIVITY:g} %, got {percent!r}")
        self.sensitivity = percent

    def reset(self) -> None:
        """Forget the filter's history (the drives were off, or a stop)."""
        self._residuals.clear()
        self._models.clear()

    @property
    def thresholds(self) -> np.ndarray:
        """(6,) [N m] the static part of each axis's threshold."""
        return THRESHOLD_SHARE * self.peak * self.sensitivity / 100.0

    def check(self, measured: np.ndarray, model: np.ndarray) -> Collision | None:
        """One cycle: ``measured`` and ``model`` joint torques (6,) [N m]; the first axis beyond
        its threshold, or None."""
        if self.sensitivity == 0.0:
            return None
        measured = np.asarray(measured, dtype=float)
        model = np.asarray(model, dtype=float)
        self._residuals.append(measured - model)
        self._models.append(model)
        if len(self._residuals) < FILTER_PERIODS:
            return None
        residual = np.mean(self._residuals, axis=0)
        change = np.max(self._models, axis=0) - np.min(self._models, axis=0)
        limit = self.thresholds + DYNAMIC_SHARE * change * self.sensitivity / 100.0
        level = np.abs(residual) / limit
        self.peak_level = np.maximum(self.peak_level, level)
        worst = int(np.argmax(level))
        if level[worst] > 1.0:
            return Collision(worst + 1, float(residual[worst]), float(limit[worst]))
        return None
