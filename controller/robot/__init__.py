"""What the robot is: its file, limits and kinematics.

``load_robot("sr4c")`` returns a :class:`RobotModel` (SI units: m, rad) with ``fk``,
``jacobian``, ``manipulability`` and two IK questions: ``ik_all`` (every solution: eight branches,
vectorised, with turns and limits on demand; the OPW or UR closed form) and ``ik_nearest`` (the
one within limits nearest given joints; numeric for arms without a closed form).
"""

from controller.robot.kinematics_closed import BRANCH_LABELS, BranchSolutions, branch_label, branch_parts
from controller.robot.model import JointLimits, RobotModel, load_robot

__all__ = ["BRANCH_LABELS", "BranchSolutions", "JointLimits", "RobotModel", "branch_label",
           "branch_parts", "load_robot"]
