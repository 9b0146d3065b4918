"""Teaching tools of the pendant, as pure functions: tool (TCP) and user frame calibration,
the cell's table of named tools and frames, touch-up.

- :mod:`tcp` solves a tool from touches of one fixed point (:func:`calibrate_tcp`);
- :mod:`user_frame` a user frame from three points (:func:`calibrate_frame`);
- :mod:`table` reads and stores ``tools.yaml`` beside the programs (:func:`load_table`,
  :func:`store`), which programs use by name (``TOOL gripper``);
- :mod:`touchup` stores the robot's pose into the point of the motion under the cursor
  (:func:`touch_up`), with the TOOL and FRAME in effect at that line.

The cycle times of a program's runs are the motion kernel's
(``controller.runtime.kernel.cycle_times``): it measures them every period.

Transforms are named ``a2b`` in the style of pytransform3d; as everywhere in this project,
``a2b`` is the pose of frame b in frame a (``world2flange``: the flange in the world,
``flange2tcp``: the tool on the flange). SI inside: metres and radians.
"""

from controller.teach.table import CellTable, Entry, load_table, store, table_path
from controller.teach.tcp import MIN_SPREAD, TcpCalibration, calibrate_tcp
from controller.teach.touchup import touch_up, touch_up_target
from controller.teach.user_frame import FrameCalibration, calibrate_frame

__all__ = ["MIN_SPREAD", "CellTable", "Entry", "FrameCalibration",
           "TcpCalibration", "calibrate_frame", "calibrate_tcp", "load_table", "store",
           "table_path", "touch_up", "touch_up_target"]
