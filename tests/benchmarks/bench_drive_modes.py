"""Profile-position and homing round trips with the emulated drives, and the bare python-can peer.

Used by ``bench_bus.py`` (keys ``drive_modes`` and ``bare_python_can_round_trips``). A
third-party master built on canopen's public API (``RemoteNode``, PDO maps, ``network.sync``)
drives node 1 on a virtual channel, each SYNC sent as soon as the previous answer is in:

- ``sdo_upload_us``: one expedited SDO upload (0x6041) through canopen's SDO client;
- ``pdo_cycle_us``: RPDO 1 (controlword + target) + SYNC -> TPDO 1 (statusword + position);
- ``pp_move``: a 5 deg profile-position move with the set-point handshake (RPDO bit 4 ->
  statusword bit 12, then bit 10 target reached): SYNCs needed, wall ms, us per SYNC;
- ``homing_35`` / ``homing_19``: homing on the current position / on the home switch from
  6 deg away: SYNCs until attained, wall ms.

The peer, measured in the same run on the stock python-can virtual bus with a Notifier-driven
responder and no CANopen at all: the same SDO request/answer and RPDO + SYNC -> TPDO frames.
"""

from __future__ import annotations

import contextlib
import math
import statistics
import struct
import threading
import time

import can
import canopen

from controller.drives import emulate_drives
from controller.fieldbus import EDS_PATH

TIMEOUT = 1.0


class Master:
    """canopen master of node 1 with RPDO 1 / TPDO 1 mapped, SYNC sent by hand."""

    def __init__(self, channel: str, bus: dict | None = None, eds: str = str(EDS_PATH)):
        self.network = canopen.Network()
        self.network.connect(**(bus or {"interface": "virtual", "channel": channel}))
        node = self.node = self.network.add_node(1, eds)
        node.sdo[0x2010].raw = 0
        node.tpdo.read()
        node.rpdo.read()
        tpdo, rpdo = node.tpdo[1], node.rpdo[1]
        tpdo.clear()
        tpdo.add_variable(0x6041)
        tpdo.add_variable(0x6064)
        tpdo.trans_type = 1
        tpdo.enabled = True
        rpdo.clear()
        rpdo.add_variable(0x6040)
        rpdo.add_variable(0x607A)
        rpdo.trans_type = 1
        rpdo.enabled = True
        node.tpdo.save()
        node.rpdo.save()
        self.received = threading.Event()
        tpdo.add_callback(lambda pdo: self.received.set())
        self.network.nmt.state = "OPERATIONAL"
        self.tpdo, self.rpdo = tpdo, rpdo

    def cycle(self, controlword: int, target: int) -> tuple[int, int]:
        """One SYNC period: RPDO, SYNC, wait for TPDO; returns (statusword, position)."""
        self.rpdo["Controlword"].raw = controlword
        self.rpdo["Target position"].raw = target
        self.received.clear()
        self.rpdo.transmit()
        self.network.sync.transmit()
        if not self.received.wait(TIMEOUT):
            raise RuntimeError("no TPDO within 1 s")
        return self.tpdo["Statusword"].raw, self.tpdo["Position actual value"].raw

    def close(self):
        self.network.disconnect()


def _enable(master: Master, mode: int) -> int:
    node = master.node
    node.sdo[0x6060].raw = mode
    position = node.sdo[0x6064].raw
    for cw in (0x06, 0x07, 0x0F):
        master.cycle(cw, position)
    return position


def bench_drive_modes(robot, repeats: int = 300, bus: dict | None = None, eds: str = str(EDS_PATH)) -> dict:
    """The figures; ``bus``: python-can keywords of drives elsewhere (another process, with
    their ``eds``) instead of drives emulated here."""
    with emulate_drives(robot, channel="bench-modes") if bus is None else contextlib.nullcontext():
        master = Master("bench-modes", bus, eds)
        try:
            node = master.node
            j1 = robot.joints[0]
            ipr = j1.encoder_increments * j1.gear_ratio / (2 * math.pi)
            sdo = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                node.sdo[0x6041].raw
                sdo.append(time.perf_counter() - t0)
            position = _enable(master, 1)
            pdo = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                master.cycle(0x0F, position)
                pdo.append(time.perf_counter() - t0)
            moves = []
            for k in range(3):
                target = position + round(math.radians(5.0 if k % 2 == 0 else -5.0) * ipr)
                t0, syncs = time.perf_counter(), 0
                status, _ = master.cycle(0x1F, target)
                syncs += 1
                while not status & (1 << 12):
                    status, _ = master.cycle(0x1F, target)
                    syncs += 1
                status, _ = master.cycle(0x0F, target)
                syncs += 1
                while not status & (1 << 10):
                    status, _ = master.cycle(0x0F, target)
                    syncs += 1
                moves.append((time.perf_counter() - t0, syncs))
                position = target
            homing = {}
            for method, start in ((35, 0.0), (19, 6.0)):
                node.sdo[0x6098].raw = method
                node.sdo[0x6099][1].raw = round(math.radians(90.0) * ipr)
                node.sdo[0x6099][2].raw = round(math.radians(10.0) * ipr)
                _enable(master, 1)
                target = round(math.radians(start) * ipr)
                node.sdo[0x607A].raw = target                 # go to the start by PP
                status, _ = master.cycle(0x1F, target)
                while not status & (1 << 10) or status & (1 << 12):
                    status, _ = master.cycle(0x0F, target)
                node.sdo[0x6060].raw = 6
                t0, syncs = time.perf_counter(), 0
                status, _ = master.cycle(0x1F, target)
                syncs += 1
                while status & 0x3400 not in (0x1000, 0x1400):
                    if status & 0x2000:
                        raise RuntimeError(f"homing method {method} failed")
                    status, _ = master.cycle(0x1F, target)
                    syncs += 1
                homing[f"homing_{method}"] = {"syncs": syncs,
                                              "wall_ms": round((time.perf_counter() - t0) * 1e3, 2)}
        finally:
            master.close()
    wall, syncs = min(moves)
    return {
        "sdo_upload_us": round(statistics.median(sdo) * 1e6, 1),
        "pdo_cycle_us": round(statistics.median(pdo) * 1e6, 1),
        "pp_move": {"degrees": 5.0, "syncs": syncs, "wall_ms": round(wall * 1e3, 2),
                    "us_per_sync": round(wall / syncs * 1e6, 1)},
        **homing,
    }


def bench_bare_round_trips(repeats: int = 300) -> dict:
    """The same SDO and PDO round trips on stock python-can, a Notifier responder, no CANopen."""
    channel = "bench-bare-round-trips"
    master_bus = can.Bus(interface="virtual", channel=channel)
    drive_bus = can.Bus(interface="virtual", channel=channel)
    answered = threading.Event()

    class Drive(can.Listener):
        def on_message_received(self, msg):
            if msg.arbitration_id == 0x601:
                drive_bus.send(can.Message(arbitration_id=0x581, data=b"\x4b\x41\x60\x00\x37\x02\x00\x00",
                                           is_extended_id=False))
            elif msg.arbitration_id == 0x080:
                drive_bus.send(can.Message(arbitration_id=0x181, data=bytes(6), is_extended_id=False))

    class Master(can.Listener):
        def on_message_received(self, msg):
            if msg.arbitration_id in (0x581, 0x181):
                answered.set()

    notifiers = [can.Notifier(drive_bus, [Drive()], 0.05), can.Notifier(master_bus, [Master()], 0.05)]
    try:
        def sdo():
            answered.clear()
            master_bus.send(can.Message(arbitration_id=0x601, data=b"\x40\x41\x60\x00\x00\x00\x00\x00",
                                        is_extended_id=False))
            answered.wait(TIMEOUT)

        def pdo(k):
            answered.clear()
            master_bus.send(can.Message(arbitration_id=0x201, data=struct.pack("<Hi", 0x0F, k),
                                        is_extended_id=False))
            master_bus.send(can.Message(arbitration_id=0x080, data=b"", is_extended_id=False))
            answered.wait(TIMEOUT)

        times_sdo, times_pdo = [], []
        for k in range(repeats):
            t0 = time.perf_counter()
            sdo()
            times_sdo.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            pdo(k)
            times_pdo.append(time.perf_counter() - t0)
    finally:
        for n in notifiers:
            n.stop()
        master_bus.shutdown()
        drive_bus.shutdown()
    return {"sdo_round_trip_us": round(statistics.median(times_sdo) * 1e6, 1),
            "pdo_cycle_us": round(statistics.median(times_pdo) * 1e6, 1)}
