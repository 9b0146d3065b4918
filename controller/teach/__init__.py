"""Teaching tools of the pendant, as pure functions: tool (TCP) and user frame calibration,
and the cell's table of named tools and frames.

:mod:`tcp` solves a tool from touches of one fixed point (:func:`calibrate_tcp`),
:mod:`user_frame` a user frame from three points (:func:`calibrate_frame`), :mod:`table` reads
and stores ``tools.yaml`` beside the programs (:func:`load_table`, :func:`store`), which
programs use by name (``TOOL gripper``). Transforms are named
``a2b`` (the pose of frame b in frame a, as pytransform3d names them): ``world2flange``,
``flange2tcp``, ``world2frame``. SI inside: metres and radians.
"""

from controller.teach.table import CellTable, Entry, load_table, store, table_path
from controller.teach.tcp import MIN_SPREAD, TcpCalibration, calibrate_tcp
from controller.teach.user_frame import FrameCalibration, calibrate_frame

__all__ = ["MIN_SPREAD", "CellTable", "Entry", "FrameCalibration", "TcpCalibration",
           "calibrate_frame", "calibrate_tcp", "load_table", "store", "table_path"]
