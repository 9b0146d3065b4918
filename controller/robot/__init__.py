"""What the robot is: its file, limits and kinematics.

``load_robot("sr4c")`` returns a :class:`RobotModel` (SI units: m, rad) with ``fk``,
``jacobian``, ``manipulability``, ``ik_branches`` (closed form, eight branches, vectorised),
``ik_all``, ``ik`` (nearest within limits), ``nearest_turns`` and ``ik_numeric`` (Pinocchio).
"""

from controller.robot.kinematics_closed import BRANCH_LABELS, BranchSolutions, branch_label, branch_parts
from controller.robot.model import JointLimits, RobotModel, load_robot

__all__ = ["BRANCH_LABELS", "BranchSolutions", "JointLimits", "RobotModel", "branch_label",
           "branch_parts", "load_robot"]
