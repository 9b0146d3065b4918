"""socketcand's discovery beacon: the served bus announced by UDP, so that a client finds it.

socketcand sends, at most every three seconds, an XML ``<CANBeacon>`` to UDP port 42000 naming
the device, its URL (``can://host:port``) and its buses (``doc/protocol.md``, "Service
discovery"); python-can's ``can.detect_available_configs(interfaces=["socketcand"])`` listens
for one for 3.1 s and turns it into ``can.Bus`` keywords. :class:`Beacon` sends it for a
:class:`~controller.canbridge.server.SocketcandServer` to this machine only (127.0.0.1) unless
told where.
"""

from __future__ import annotations

import math
import socket
import threading
import xml.etree.ElementTree as ET

from controller.errors import BusConfigError

#: socketcand's discovery port.
BEACON_PORT = 42000
#: Seconds between beacons: socketcand sends one at most every 3 s, python-can waits 3.1 s.
INTERVAL = 2.0


def beacon_xml(name: str, url: str, buses, description: str = "") -> bytes:
    """The beacon's XML (escaped by ElementTree) for device ``name`` serving ``buses`` at ``url``."""
    root = ET.Element("CANBeacon", name=name, type="SocketCAN", description=description)
    ET.SubElement(root, "URL").text = url
    for bus in buses:
        ET.SubElement(root, "Bus", name=bus)
    return ET.tostring(root)


class Beacon:
    """Announces a server's bus every ``interval`` seconds to ``target`` until :meth:`shutdown`.

    Parameters
    ----------
    server : SocketcandServer
    target : (host, port)
        Where the beacons go (default this machine's socketcand discovery port).
    interval : float
        [s], 0.1 to 3 (socketcand's longest).
    """

    def __init__(self, server, target=("127.0.0.1", BEACON_PORT), interval: float = INTERVAL,
                 name: str | None = None):
        if not (isinstance(interval, (int, float)) and math.isfinite(interval) and 0.1 <= interval <= 3.0):
            raise BusConfigError(f"beacon interval {interval!r}: 0.1 to 3 s (socketcand sends one at least every 3 s)")
        self.target = target
        self.interval = float(interval)
        self.payload = beacon_xml(name or socket.gethostname(), server.url, [server.channel],
                                  "robot-cell emulated CiA 402 drives")
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._stop = threading.Event()
        self._closed = False
        self._thread = threading.Thread(target=self._run, name=f"canbridge-beacon-{server.port}", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            try:
                self._sock.sendto(self.payload, self.target)
            except OSError:      # nobody may be listening; the next one tries again
                pass
            if self._stop.wait(self.interval):
                return

    def shutdown(self) -> None:
        """Stop announcing (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._sock.close()

    def __enter__(self) -> "Beacon":
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown()
