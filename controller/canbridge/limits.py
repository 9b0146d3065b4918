"""What a socketcand server accepts: its clients' limits and the address it may listen on."""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass

from controller.canbridge import protocol
from controller.errors import BusConfigError


@dataclass(frozen=True)
class Limits:
    """What one server and each of its clients may take.

    Attributes
    ----------
    max_clients : int
        Connections served at once; one more is answered ``< error too many clients ... >``
        and closed.
    max_element : int
        Longest element accepted [characters, ``<`` to ``>``].
    frames_per_s : float
        Elements (frames and commands) read per client per second; above the 8,000 8-byte
        frames a 1 Mbit/s CAN bus carries [1/s].
    burst : int
        Elements a client may send at once before ``frames_per_s`` applies.
    backlog_bytes : int
        Output a client may leave unread beyond its socket buffer before it is dropped [bytes].
    send_buffer : int
        The kernel's send buffer for each client socket (SO_SNDBUF) [bytes].
    open_within : float
        A client that has not opened the bus this long after connecting is closed, so that
        idle connections cannot hold every place [s].
    """

    max_clients: int = 16
    max_element: int = protocol.MAX_ELEMENT
    frames_per_s: float = 20_000.0
    burst: int = 500
    backlog_bytes: int = 256 * 1024
    send_buffer: int = 256 * 1024
    open_within: float = 10.0

    def __post_init__(self):
        for name in ("max_clients", "max_element", "burst", "backlog_bytes", "send_buffer"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise BusConfigError(f"bridge limit {name}={value!r}: must be a whole number >= 1")
        if self.max_element < 16:
            raise BusConfigError(f"bridge limit max_element={self.max_element}: at least 16 characters "
                                 "(an open element with its bus name)")
        for name in ("frames_per_s", "open_within"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < float("inf"):
                raise BusConfigError(f"bridge limit {name}={value!r}: must be positive and finite")


def check_host(host: str, allow_remote: bool = False) -> str:
    """``host`` as an IP address to listen on; loopback only unless ``allow_remote``."""
    literal = "127.0.0.1" if host == "localhost" else host
    try:
        address = ipaddress.ip_address(literal)
    except ValueError:
        raise BusConfigError(f"host {host!r}: give an IP address to listen on, e.g. 127.0.0.1") from None
    if not address.is_loopback and not allow_remote:
        raise BusConfigError(
            f"host {host}: the bridge listens on loopback (127.0.0.1 or ::1) only, since whoever reaches "
            "the port can move the axes; to serve another address allow it explicitly "
            "(allow_remote=True, --allow-remote)")
    return str(address)
