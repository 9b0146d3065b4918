"""Load identification: what hangs on the flange, found from the drives' torques.

As the vendors' routines (ABB LoadIdentify, KUKA load data determination, FANUC payload
identification) do, the arm moves axes 3, 5 and 6 through an excitation path in a safe pose
(:mod:`~controller.identification.excitation`) while the drives report their torques; a least-squares
fit with Pinocchio's joint-torque regressor (:mod:`~controller.identification.fit`) gives the
payload's mass, centre of gravity and, where the run can tell, its inertia, each with its
uncertainty; :mod:`~controller.identification.routine` is the run itself.
"""

from controller.identification.excitation import ExcitationPath, excitation_path
from controller.identification.fit import IdentificationError, LoadEstimate, fit_load
from controller.identification.routine import LoadIdentification, identify_on_master

__all__ = ["ExcitationPath", "IdentificationError", "LoadEstimate", "LoadIdentification",
           "excitation_path", "fit_load", "identify_on_master"]
