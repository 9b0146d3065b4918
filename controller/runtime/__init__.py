"""The virtual controller: state machine, modes, jog, run/step/hold/stop, E-stop, alarms, I/O, API.

``VirtualController(...)`` is the cabinet (see docs/api.md); ``controller.connect()`` gives a
:class:`Session`; ``ControllerServer`` serves it on a loopback socket and ``ControllerClient``
talks to that. Modules: ``states`` (state machine), ``modes`` (T1/T2/AUTO, enabling switch),
``jog``, ``program`` (a program run), ``executor`` and ``ramp`` (time-scaled execution),
``alarms``, ``io`` and ``peripherals`` (the cell file that answers the outputs), ``api`` (commands, validation, sessions), ``handlers`` and
``program_files`` (the commands), ``server``/``client``, ``planning`` (where planning runs),
``batch``/``summary`` (``controller run``), ``commands`` (the CLI).
"""

from controller.runtime.api import Event, Reply, Session
from controller.runtime.client import ControllerClient
from controller.runtime.controller import VirtualController
from controller.runtime.server import ControllerServer

__all__ = ["ControllerClient", "ControllerServer", "Event", "Reply", "Session", "VirtualController"]
