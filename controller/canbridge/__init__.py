"""The emulated drives' bus for masters in other processes: a socketcand server.

python-can's ``virtual`` bus lives in one process and this machine may have no ``vcan``; the
bridge serves any python-can bus over TCP in socketcand's protocol, so that the whole client of
a master elsewhere is python-can's own
``can.Bus(interface="socketcand", host="127.0.0.1", port=PORT, channel=NAME)`` (or
``canopen.Network().connect(...)`` with the same keywords; a C or PLC master can use socketcand's
protocol or ``socketcandcl``). :class:`SocketcandServer` is the server, :class:`Limits` what it
accepts, :class:`Beacon` socketcand's discovery beacon for it;
:mod:`~controller.canbridge.protocol` the protocol itself.
"""

from controller.canbridge.beacon import Beacon
from controller.canbridge.limits import Limits, check_host
from controller.canbridge.server import BridgeStatistics, SocketcandServer

__all__ = ["Beacon", "BridgeStatistics", "Limits", "SocketcandServer", "check_host"]
