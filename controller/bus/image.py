"""What the master receives, as it arrives: the TPDO process image, boot-ups and heartbeats.

Handlers run in whichever thread receives (the cycling thread, or python-can's Notifier
during SDO configuration); each writes its own slots, so no lock is needed.
"""

from __future__ import annotations

import threading

from controller.bus.config import TPDO1, TPDO2


class ProcessImage:
    """Latest TPDO values of ``n`` axes (drive units), with per-cycle freshness.

    Attributes
    ----------
    status, position, velocity, torque, current : list of int, length n
        0x6041, 0x6064 [increments], 0x606C [increments/s], 0x6077 [per mille of rated torque],
        0x6078 [per mille of rated current].
    fresh1, fresh2 : list of bool
        TPDO 1 / 2 arrived since :meth:`new_cycle`.
    booted : list of bool
        A boot-up arrived since :meth:`expect_boot`.
    last_heartbeat : list of float or None
        Bus time of each node's last heartbeat (or boot-up).
    """

    def __init__(self, n: int):
        self.n = n
        self.status = [0] * n
        self.position = [0] * n
        self.velocity = [0] * n
        self.torque = [0] * n
        self.current = [0] * n
        self.fresh1 = [False] * n
        self.fresh2 = [False] * n
        self.count = 0
        self.expected = 2 * n
        self.complete = threading.Event()
        self.signal = True
        self.booted = [False] * n
        self.all_booted = threading.Event()
        self.last_heartbeat: list[float | None] = [None] * n

    def subscribe(self, network, node_ids) -> None:
        """Register the handlers of TPDO 1 (0x180 + id), TPDO 2 (0x280 + id), NMT error control."""
        for i, node_id in enumerate(node_ids):
            network.subscribe(0x180 + node_id, self._tpdo1(i))
            network.subscribe(0x280 + node_id, self._tpdo2(i))
            network.subscribe(0x700 + node_id, self._heartbeat(i))

    def new_cycle(self, signal: bool = True) -> None:
        """Forget freshness: the next SYNC's TPDOs are awaited; ``signal``: :attr:`complete` is
        set when they are all in (for a master that waits on it; one that receives them in its
        own thread asks :meth:`all_in`)."""
        self.fresh1 = [False] * self.n
        self.fresh2 = [False] * self.n
        self.count = 0
        self.signal = signal
        if self.complete.is_set():
            self.complete.clear()

    def all_in(self) -> bool:
        return self.count >= self.expected

    def expect_boot(self) -> None:
        self.booted = [False] * self.n
        self.all_booted.clear()

    def _arrived(self) -> None:
        self.count += 1
        if self.count >= self.expected and self.signal:
            self.complete.set()

    def _tpdo1(self, i: int):
        def on_tpdo1(can_id, data, timestamp):
            if len(data) == TPDO1.size:
                self.status[i], self.position[i] = TPDO1.unpack(data)
                if not self.fresh1[i]:
                    self.fresh1[i] = True
                    self._arrived()
        return on_tpdo1

    def _tpdo2(self, i: int):
        def on_tpdo2(can_id, data, timestamp):
            if len(data) == TPDO2.size:
                self.velocity[i], self.torque[i], self.current[i] = TPDO2.unpack(data)
                if not self.fresh2[i]:
                    self.fresh2[i] = True
                    self._arrived()
        return on_tpdo2

    def _heartbeat(self, i: int):
        def on_heartbeat(can_id, data, timestamp):
            if not data:
                return
            self.last_heartbeat[i] = timestamp
            if data[0] == 0:
                self.booted[i] = True
                if all(self.booted):
                    self.all_booted.set()
        return on_heartbeat
