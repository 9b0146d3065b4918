"""The cabinet's CANopen master on python-can: boot, configure, enable and cycle CiA 402 drives.

```python
from controller.bus import CanopenMaster
from controller.drives import emulate_drives
with emulate_drives(robot, interface="virtual", channel="cell") as drives:   # nodes 1-6
    with CanopenMaster(robot, simulation=drives.simulation, interface="virtual", channel="cell") as master:
        master.start()
        feedback = master.cycle(q_target)      # (6,) rad
```

The master side only: its clocks, SDO configuration, process image, alarms and supervision.
It never imports the emulated drives (:mod:`controller.drives`); what both sides share lives in
:mod:`controller.fieldbus`, and :mod:`controller.cell` composes them. The master's API (shapes,
units, errors) is described in ``controller/bus/API.md``.
"""

from controller.bus.feedback import Alarm, BusStatistics, Feedback, emcy_meaning
from controller.bus.master import CanopenMaster
from controller.fieldbus.busload import BusLoadWarning, predict_load
from controller.fieldbus.faults import FaultInjector

__all__ = [
    "Alarm", "BusLoadWarning", "BusStatistics", "CanopenMaster", "FaultInjector",
    "Feedback", "emcy_meaning", "predict_load",
]
