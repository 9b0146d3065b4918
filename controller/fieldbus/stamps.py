"""Timestamps a transport can represent: what crosses a bus whose frames carry narrow stamps.

Most of python-can's interfaces either ignore a sent frame's timestamp (the hardware stamps it)
or carry it as a float (``virtual``), so epoch seconds cross them unchanged. Some pack it into
a narrower field: the ``serial`` interface sends 32-bit milliseconds, and refuses a frame stamped
with epoch time ("Timestamp is out of range": 1.8e12 ms do not fit). On such a transport

- a frame sent carries its time counted from the moment the bus was opened, wrapped to the
  field's width (:meth:`TransportClock.wire`), so a bus may run for ever;
- a frame received carries the sender's count, not this process's clock: it is stamped anew
  on receipt (:meth:`TransportClock.received`), so the drives' SYNC intervals, watchdogs and
  bus logs keep one time base.
"""

from __future__ import annotations

import time

import can

#: python-can interfaces whose frames carry the sender's timestamp in a narrow field, as
#: (resolution [s], the count at which it wraps): ``serial`` packs unsigned 32-bit milliseconds
NARROW_STAMPS = {"serial": (0.001, 2 ** 32)}


def interface_of(bus: can.BusABC) -> str | None:
    """python-can's name of ``bus``'s interface (from ``can.interfaces.BACKENDS``; None if
    the bus is of no listed interface, a subclass of our own for one)."""
    cls = type(bus)
    for name, (module, class_name) in can.interfaces.BACKENDS.items():
        if cls.__name__ == class_name and cls.__module__ == module:
            return name
    return None


def wire_stamp(t: float, start: float, resolution: float, count: int) -> float:
    """``t`` [s] as a field of ``count`` ticks of ``resolution`` [s] carries it: counted from
    ``start`` [s], wrapped (a whole number of ticks, so the field holds it exactly)."""
    ticks = int((t - start) / resolution) % count
    return ticks * resolution


class TransportClock:
    """The stamps of one bus: None from :func:`for_bus` where the transport carries epoch time."""

    def __init__(self, resolution: float, count: int, start: float | None = None):
        self.resolution = resolution
        self.count = count
        self.start = time.time() if start is None else start   # when the bus was opened [s]

    def wire(self, t: float) -> float:
        """The stamp to send for a frame of time ``t`` [s] (epoch)."""
        return wire_stamp(t, self.start, self.resolution, self.count)

    @staticmethod
    def received() -> float:
        """The stamp of a frame received now: this process's clock [s] (epoch)."""
        return time.time()


def for_bus(bus: can.BusABC) -> TransportClock | None:
    """The :class:`TransportClock` of ``bus`` if its frames carry narrow stamps, else None."""
    narrow = NARROW_STAMPS.get(interface_of(bus))
    return None if narrow is None else TransportClock(*narrow)
