"""The virtual controller: a motion kernel (the cyclic task) and the services around it.

``VirtualController(...)`` is the cabinet (see docs/api.md and docs/architecture.md);
``controller.connect()`` gives a :class:`Session`; ``ControllerServer`` serves it on a socket
and ``ControllerClient`` talks to that.

Kernel side (the cyclic task; its own process on the realtime clock): ``kernel`` (the cycle),
``supervisor`` (the one owner of the setpoint), ``safety`` (alarms, E-stop, watchdogs),
``kernel_commands``, ``run_state`` (a program run's steps and its RunState), ``jog``,
``executor`` and ``ramp`` (time-scaled execution), ``states``, ``modes``, ``io`` and
``peripherals`` (the cell file that answers the outputs), ``alarms``,
``recorder``, ``snapshot``. Service side: ``cabinet`` (the VirtualController), ``registry``
(every command declared once), ``service_commands``, ``feeder`` (interpreter and planner of a
run), ``planning``, ``sessions``, ``wire`` (JSON-RPC 2.0 framing), ``server``/``client``.
Between them: ``port`` and ``kernel_process``. The CLI: ``commands``, ``batch``, ``summary``.
"""

from controller.runtime.cabinet import VirtualController
from controller.runtime.client import ControllerClient
from controller.runtime.server import ControllerServer
from controller.runtime.sessions import Session
from controller.runtime.wire import Event, Reply

__all__ = ["ControllerClient", "ControllerServer", "Event", "Reply", "Session", "VirtualController"]
