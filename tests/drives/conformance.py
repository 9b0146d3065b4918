"""A foreign master for the CiA 301 / CiA 402 conformance tests: canopen's public API and raw frames.

:func:`foreign_master` connects a ``canopen.Network`` to the drives' channel with one
``BaseNode402`` (node 1), in one of three SYNC situations the drives must all handle:

- ``"running"``: SYNC every 4 ms, the drives' interpolation period 0x60C2;
- ``"stopped"``: no SYNC at all;
- ``"other"``: SYNC every 10 ms while 0x60C2 stays at 4 ms.

:class:`SteppedSync` instead sends RPDOs and SYNC on simulated bus time (raw frames with their
stamps), for drives that take their time from the frames (lockstep): long moves cost no wall
time, and no thread of this process can make a SYNC late.

Nothing here imports from ``controller`` (the drives are whatever answers on the channel).
"""

from __future__ import annotations

import contextlib
import math
import struct
import threading
import time

import can
import canopen
from canopen.sdo import SdoAbortedError

SYNC_MODES = ("running", "stopped", "other")
SYNC_PERIODS = {"running": 0.004, "stopped": None, "other": 0.010}
NODE = 1


@contextlib.contextmanager
def foreign_master(channel: str, eds: str, sync: str = "stopped", operational: bool = True):
    """(network, node) with the drives in OPERATIONAL (unless told not to) and SYNC as ``sync``."""
    network = canopen.Network()
    network.NOTIFIER_CYCLE = 0.05
    network.connect(interface="virtual", channel=channel)
    try:
        node = canopen.BaseNode402(NODE, eds)
        node.sdo.RESPONSE_TIMEOUT = 2.0
        network.add_node(node)
        node.nmt.state = "PRE-OPERATIONAL"
        node.sdo[0x2010].raw = 0          # no SYNC-loss watchdog: SYNC is wall-clock and may stop
        if operational:
            node.nmt.state = "OPERATIONAL"
        period = SYNC_PERIODS[sync]
        if period:
            network.sync.start(period)
        yield network, node
    finally:
        network.sync.stop()
        network.disconnect()


def increments_per_rad(node) -> float:
    """From the drive's own encoder resolution 0x608F and gear ratio 0x6091."""
    encoder = node.sdo[0x608F][1].raw / node.sdo[0x608F][2].raw
    gear = node.sdo[0x6091][1].raw / node.sdo[0x6091][2].raw
    return encoder * gear / (2 * math.pi)


def abort_code(write) -> int | None:
    """The SDO abort code ``write()`` ends with (None if it succeeds)."""
    try:
        write()
    except SdoAbortedError as exc:
        return exc.code
    return None


def enable(node, mode: int) -> None:
    """Mode ``mode`` and OPERATION ENABLED over SDO (no PDO needed)."""
    node.sdo[0x6060].raw = mode
    for controlword in (0x06, 0x07, 0x0F):
        node.sdo[0x6040].raw = controlword


def wait_for(condition, timeout: float = 3.0, poll: float = 0.002) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(poll)
    return condition()


class FrameCounter:
    """Counts (and keeps the lengths and times of) the frames of some COB-IDs on the network."""

    def __init__(self, network, *cob_ids: int):
        self.frames: list[tuple[float, int, int]] = []   # (the frame's bus time, cob id, length)
        self._lock = threading.Lock()
        for cob_id in cob_ids:
            network.subscribe(cob_id, self._on_frame)

    def _on_frame(self, can_id: int, data, timestamp: float) -> None:
        with self._lock:
            self.frames.append((timestamp, can_id, len(data)))   # stamped by its sender

    def clear(self) -> None:
        with self._lock:
            self.frames.clear()

    def count(self, cob_id: int | None = None) -> int:
        with self._lock:
            return sum(1 for _, c, _ in self.frames if cob_id is None or c == cob_id)

    def times(self, cob_id: int) -> list[float]:
        with self._lock:
            return [t for t, c, _ in self.frames if c == cob_id]


class SteppedSync:
    """Raw frames stamped with simulated bus time, for drives that take their time from the
    frames' stamps (lockstep): RPDO 1 (controlword, target position) and SYNC, and the frames
    of ``cob_ids`` the drives send back. ``bus``: a python-can virtual bus on the channel that
    keeps the stamps of the frames it sends (``preserve_timestamps``) and that the drives take
    for their master's (in lockstep a third node's frames do not move bus time on). Bus time
    starts an hour ahead of the wall clock."""

    def __init__(self, bus: can.BusABC, period: float = 0.004, cob_ids=(0x180 + NODE,)):
        self.bus = bus
        self.bus.set_filters([{"can_id": cob_id, "can_mask": 0x7FF} for cob_id in cob_ids])
        self.period = period
        self.time = time.time() + 3600.0
        self.ticks = 0                               # the 1 ms ticks :meth:`run` sent
        self.kept: list[can.Message] = []            # the frames :meth:`drain` took

    def send(self, can_id: int, data: bytes, after: float) -> None:
        """``data`` on ``can_id``, ``after`` [s] of bus time after the frame before."""
        self.time += after
        self.bus.send(can.Message(arbitration_id=can_id, data=data, is_extended_id=False, timestamp=self.time))

    def set_point(self, controlword: int, target: int, after: float = 0.0) -> None:
        """RPDO 1: controlword and target position."""
        self.send(0x200 + NODE, struct.pack("<Hi", controlword, target), after)

    def cycle(self, controlword: int, target: int) -> tuple[int, int]:
        """One period, RPDO 1 then SYNC: (statusword, position actual value) of the TPDO 1 that
        answers it (synchronous), before anything else goes out."""
        self.set_point(controlword, target, 0.5 * self.period)
        self.send(0x080, b"", 0.5 * self.period)
        answer = self.bus.recv(timeout=2.0)
        assert answer is not None, "no TPDO 1 after SYNC"
        statusword, position = struct.unpack_from("<Hi", answer.data)
        return statusword, position

    def run(self, seconds: float, sync_period: float | None, until=None, check_every: int = 5) -> float:
        """``seconds`` [s] of bus time in 1 ms ticks, with SYNC every ``sync_period`` [s] (None:
        no SYNC); the other ticks are an RPDO 1 (controlword 0) to node 2, which a drive in
        PRE-OPERATIONAL drops: it only moves bus time on, as a master's traffic to other nodes
        does. Stops once ``until()`` holds (asked every ``check_every`` ticks); returns the bus
        time spent [s]. The frames that come back wait for :meth:`drain`."""
        tick = 0.001
        every = None if sync_period is None else max(1, round(sync_period / tick))
        for k in range(1, round(seconds / tick) + 1):
            self.ticks += 1                          # (the SYNC schedule runs on across calls)
            if every is not None and self.ticks % every == 0:
                self.send(0x080, b"", tick)
            else:
                self.send(0x200 + NODE + 1, b"\x00\x00\x00\x00\x00\x00", tick)
            if until is not None and k % check_every == 0 and until():
                return k * tick
        return round(seconds / tick) * tick

    def drain(self, quiet: float = 0.1) -> list[can.Message]:
        """:attr:`kept`, with the frames (``cob_ids``) received until none came for ``quiet``
        [s] of wall time (the frames' stamps, not their arrival, are their bus time)."""
        self.kept.extend(self.received(quiet))
        return self.kept

    def received(self, quiet: float = 0.5) -> list[can.Message]:
        """The frames received until none came for ``quiet`` [s] of wall time."""
        frames = []
        while (msg := self.bus.recv(timeout=quiet)) is not None:
            frames.append(msg)
        return frames

    def shutdown(self) -> None:
        self.bus.shutdown()
