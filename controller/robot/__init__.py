"""What the robot is: its file, limits and kinematics.

``load_robot("sr4c")`` returns a :class:`RobotModel` (SI units: m, rad).
"""

from controller.robot.model import JointLimits, RobotModel, load_robot

__all__ = ["JointLimits", "RobotModel", "load_robot"]
