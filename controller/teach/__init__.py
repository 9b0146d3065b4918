"""Teaching tools of the pendant, as pure functions: tool (TCP) and user frame calibration.

:mod:`tcp` solves a tool from touches of one fixed point (:func:`calibrate_tcp`),
:mod:`user_frame` a user frame from three points (:func:`calibrate_frame`). Transforms are named
``a2b`` (the pose of frame b in frame a, as pytransform3d names them): ``world2flange``,
``flange2tcp``, ``world2frame``. SI inside: metres and radians.
"""

from controller.teach.tcp import MIN_SPREAD, TcpCalibration, calibrate_tcp
from controller.teach.user_frame import FrameCalibration, calibrate_frame

__all__ = ["MIN_SPREAD", "FrameCalibration", "TcpCalibration", "calibrate_frame",
           "calibrate_tcp"]
