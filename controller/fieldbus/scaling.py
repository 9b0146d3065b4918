"""Drive units <-> SI: the one place where increments, per mille and ms meet rad, N m and s.

A CiA 402 drive counts position in encoder increments at the motor (0x6064, 0x607A), velocity
in increments per second (0x606C), torque in per mille of the motor's rated torque (0x6077).
The joint turns ``1 / gear_ratio`` of a motor turn, so one joint radian is
``encoder_increments * gear_ratio / (2 pi)`` increments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1
INT16_MIN, INT16_MAX = -(2**15), 2**15 - 1


@dataclass(frozen=True)
class AxisScaling:
    """Conversion factors of one axis.

    Attributes
    ----------
    increments_per_rad : float
        Encoder increments per joint radian.
    rated_torque : float
        Motor rated torque [N m]; 0x6077 = 1000 means this torque.
    gear_ratio : float
        Motor turns per joint turn.
    """

    increments_per_rad: float
    rated_torque: float
    gear_ratio: float

    @classmethod
    def of_joint(cls, joint) -> "AxisScaling":
        """From a :class:`controller.robot.description.JointSpec`."""
        return cls(joint.encoder_increments * joint.gear_ratio / (2.0 * math.pi),
                   joint.drive.rated_torque, joint.gear_ratio)

    def position_to_increments(self, q: float) -> int:
        """Joint angle [rad] -> INT32 increments (rounded; raises if it does not fit)."""
        value = round(q * self.increments_per_rad)
        if not INT32_MIN <= value <= INT32_MAX:
            raise ValueError(f"{q:.6g} rad is {value} increments, outside INT32")
        return value

    def increments_to_position(self, inc: float) -> float:
        """Increments -> joint angle [rad]."""
        return inc / self.increments_per_rad

    def velocity_to_increments(self, qd: float) -> int:
        """Joint velocity [rad/s] -> increments/s (INT32, saturated)."""
        return max(INT32_MIN, min(INT32_MAX, round(qd * self.increments_per_rad)))

    def increments_to_velocity(self, inc_per_s: float) -> float:
        return inc_per_s / self.increments_per_rad

    def torque_to_permille(self, motor_torque: float) -> int:
        """Motor torque [N m] -> per mille of rated (INT16, saturated)."""
        return max(INT16_MIN, min(INT16_MAX, round(1000.0 * motor_torque / self.rated_torque)))

    def permille_to_torque(self, permille: float) -> float:
        """Per mille of rated -> motor torque [N m]."""
        return permille * self.rated_torque / 1000.0

    def gear_fraction(self) -> tuple[int, int]:
        """0x6091 (motor revolutions, shaft revolutions) as whole numbers."""
        frac = Fraction(self.gear_ratio).limit_denominator(1000)
        return frac.numerator, frac.denominator


def scalings_of(robot) -> tuple[AxisScaling, ...]:
    """One :class:`AxisScaling` per joint of a RobotModel (or RobotDescription)."""
    return tuple(AxisScaling.of_joint(j) for j in robot.joints)


def increments_per_rad(robot) -> np.ndarray:
    """(6,) increments per joint radian, for vectorised conversions."""
    return np.array([s.increments_per_rad for s in scalings_of(robot)])


def interpolation_period_code(period: float) -> tuple[int, int]:
    """0x60C2 (value, index) for a period [s]: ``period = value * 10**index``, value 1..255.

    Raises ValueError for periods that neither milliseconds nor tenths of them express exactly.
    """
    for index in (-3, -4):
        value = period / 10.0**index
        if abs(value - round(value)) < 1e-9 and 1 <= round(value) <= 255:
            return int(round(value)), index
    raise ValueError(f"interpolation period {period} s is not a whole number of ms (or 0.1 ms) up to 255")


def interpolation_period_of(value: int, index: int) -> float:
    """0x60C2 back to seconds."""
    return value * 10.0**index
