"""The virtual controller: a motion kernel (the cyclic task) and the services around it.

``VirtualController(...)`` is the cabinet (see docs/api.md and docs/architecture.md);
``controller.connect()`` gives a :class:`Session`; ``ControllerServer`` serves it on a socket
and ``ControllerClient`` talks to that.

Three folders say where their modules run: ``kernel/`` in the motion kernel's process,
``service/`` in the cabinet's service process, ``wire/`` on both ends of a connection (the
pipe to the kernel, the JSON-RPC socket to the pendant). See docs/architecture.md.
"""

from controller.runtime.service.cabinet import VirtualController
from controller.runtime.wire.client import ControllerClient
from controller.runtime.service.server import ControllerServer
from controller.runtime.service.sessions import Session
from controller.runtime.wire.jsonrpc import Event, Reply

__all__ = ["ControllerClient", "ControllerServer", "Event", "Reply", "Session", "VirtualController"]
