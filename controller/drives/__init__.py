"""Emulated CiA 402 servo drives on python-can: the product ``controller drives`` runs.

Six drives (one per joint) as canopen ``LocalNode`` s on one network connection, with their
axis models, homing, stored parameters and EDS, for the cabinet's co-simulation and for anyone
else's CANopen master (``controller drives``, :class:`~controller.drives.standalone.StandaloneDrives`,
the pytest fixture ``emulated_drives``)::

    from controller.drives import emulate_drives
    with emulate_drives(robot, interface="virtual", channel="cell") as drives:   # nodes 1-6
        ...

The drives never import the master (:mod:`controller.bus`); what both share lives in
:mod:`controller.fieldbus`.
"""

from controller.drives.drive_set import DriveSet, emulate_drives

__all__ = ["DriveSet", "emulate_drives"]
