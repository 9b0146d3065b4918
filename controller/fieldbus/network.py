"""The CAN side shared by master and drives: buses and a stamped, counted canopen Network.

- :func:`open_bus` opens python-can's ``virtual`` interface (default) or any other python-can
  interface (``socketcan`` on ``vcan0``...). For ``virtual`` it uses
  :class:`~controller.fieldbus.virtual_bus.CellVirtualBus`, python-can's virtual bus with a
  cheaper frame copy and sender timestamps kept, so that frames carry bus time (simulated in
  lockstep). A transport whose frames carry narrow stamps
  (``serial``: 32-bit milliseconds) gets stamps it can represent (:mod:`controller.fieldbus.stamps`).
- :class:`CellNetwork` is a ``canopen.Network`` that stamps, counts and taps every frame it
  sends or receives, and consults the bus's :class:`~controller.fieldbus.faults.FaultInjector`; it
  counts frames into the bus's :class:`~controller.fieldbus.simulation.BusSimulation`, which tells a
  lockstep master when the simulated nodes have handled everything.
"""

from __future__ import annotations

import logging
import time

import can
import canopen

from controller.fieldbus import stamps
from controller.fieldbus.busload import NOMINAL_BITS, WORST_BITS
from controller.fieldbus.simulation import BusSimulation
from controller.fieldbus.virtual_bus import CellVirtualBus, as_message

logger = logging.getLogger(__name__)


def open_bus(interface: str = "virtual", channel="cell", bitrate: int = 1_000_000, **kwargs) -> can.BusABC:
    """A python-can bus: :class:`CellVirtualBus` for ``virtual``, ``can.Bus`` otherwise."""
    if interface == "virtual":
        return CellVirtualBus(channel=channel, preserve_timestamps=True, **kwargs)
    try:
        return can.Bus(interface=interface, channel=channel, **kwargs)
    except (can.CanError, OSError, ValueError, ImportError) as exc:
        from controller.errors import BusConfigError
        raise BusConfigError(f"cannot open CAN interface {interface!r} channel {channel!r}: {exc}; "
                             "use interface='virtual' or create the interface first "
                             "(e.g. 'ip link add dev vcan0 type vcan')") from exc


CYCLIC_PRIORITY = 20  # SCHED_FIFO priority of the cyclic task (1..99; kernel threads use 50)


def set_thread_priority(priority: int, thread_id: int = 0) -> bool:
    """Put a thread (the calling one, or the one of native ``thread_id``) under SCHED_FIFO at
    ``priority`` if the OS grants it."""
    import os
    try:
        os.sched_setscheduler(thread_id, os.SCHED_FIFO, os.sched_param(priority))
        return True
    except (OSError, ValueError, AttributeError):
        return False


class _Receiver(can.Listener):
    """Feeds received frames to the network: bus time, counters, taps, then canopen."""

    def __init__(self, network: "CellNetwork"):
        self.network = network

    def on_message_received(self, msg: can.Message) -> None:
        self.receive((msg,))

    def receive(self, messages) -> None:
        """Handle ``messages`` in order (the frames one pump took off the queue at once):
        python-can Messages, or a cell bus's raw frames ``(timestamp, arbitration_id, data,
        channel)`` (:mod:`controller.fieldbus.virtual_bus`: built into a Message only for a tap)."""
        net = self.network
        subscribers, taps = net.subscribers, net.taps
        scanner = net.scanner if net.scans else None
        frames = bits = bits_worst = counted = 0
        peer = net.peer_tag
        simulated = peer is not None and net.simulated()
        narrow = net.transport_clock
        for msg in messages:
            if type(msg) is tuple:              # a cell bus's data frame, as it was sent
                stamp, can_id, data, channel = msg
            else:
                if msg.is_error_frame:
                    continue
                if narrow is not None:          # the sender's count: our clock instead
                    msg.timestamp = narrow.received()
                stamp = msg.timestamp
                if msg.is_remote_frame:         # node guarding requests (RTR on 0x700 + id)
                    handler = net.remote_handlers.get(msg.arbitration_id)
                    if handler is not None:
                        handler(stamp)
                    continue
                can_id, data, channel = msg.arbitration_id, msg.data, msg.channel
            if peer is None or channel == peer:
                counted += 1
            elif simulated:                     # a third node's frame: it neither balances ours
                stamp = net.bus_time            # nor moves simulated time (its stamp is its own)
            if stamp > net.bus_time:            # before the callbacks: their answers follow it
                net.bus_time = stamp
            frames += 1
            dlc = len(data)
            bits += NOMINAL_BITS[dlc]
            bits_worst += WORST_BITS[dlc]
            if taps:
                tapped = as_message(msg)
                for tap in taps:
                    tap(tapped)
            try:
                # canopen's Network.notify, one call less per frame: the subscribers, then the scanner
                callbacks = subscribers.get(can_id)
                if callbacks:
                    for callback in callbacks:
                        callback(can_id, data, stamp)
                if scanner is not None and can_id & 0x7F not in scanner.nodes:   # (a node not heard yet)
                    scanner.on_message_received(can_id)
            except Exception:  # a callback's bug must not stop reception (canopen does the same)
                logger.exception("error handling frame 0x%03X", can_id)
        net.rx_frames += frames
        net.rx_bits += bits
        net.rx_bits_worst += bits_worst
        sim = net.simulation
        if net.drive_side:
            sim.drive_rx += counted
        else:
            sim.master_rx += counted
        if sim.waiting:
            sim.poke()

    def stop(self) -> None:
        pass


class CellNetwork(canopen.Network):
    """A canopen Network that stamps, counts and taps its frames and injects faults.

    Parameters
    ----------
    bus : can.BusABC
    role : str
        ``"master"`` or ``"drives"`` (the simulated side): which counters it advances.
    simulation : BusSimulation
    bitrate : int
        For frame durations [bit/s].
    simulated : callable () -> bool
        True while bus time is simulated (lockstep): frames are stamped with bus time that
        advances by each frame's duration; otherwise with ``time.time()``.
    """

    NOTIFIER_CYCLE = 0.02  # the receive thread notices a stop within this [s]
    POLL = 0.0005          # pump_until re-checks its condition at least this often [s]

    def __init__(self, bus: can.BusABC, role: str, simulation: BusSimulation, bitrate: int, simulated):
        super().__init__(bus)
        self.listeners = [_Receiver(self)]
        self.role = role
        self.drive_side = role == "drives"
        #: canopen's NodeScanner notes the nodes heard; the simulated drives' side has no use for it
        self.scans = not self.drive_side
        self.simulation = simulation
        self.bitrate = bitrate
        self.simulated = simulated
        self.bus_time = 0.0       # latest bus time seen or stamped [s]
        self.floor = 0.0          # frames are not stamped before this bus time [s]
        self.period = 0.004       # for delayed frames [s]
        self.taps: list = []      # callables (can.Message) -> None, for tx and rx frames
        self.remote_handlers: dict = {}   # COB-ID -> callable (timestamp) for remote frames
        self.tx_frames = self.rx_frames = 0
        self.tx_bits = self.rx_bits = self.tx_bits_worst = self.rx_bits_worst = 0
        self.dropped = 0
        self._held: list[tuple[float, int, bytes]] = []
        self._fast = isinstance(bus, CellVirtualBus)
        #: Where the transport's frames carry narrow stamps (serial): how to stamp them
        self.transport_clock = stamps.for_bus(bus)
        #: On a CellVirtualBus the frames of each side carry its tag: the lockstep counters
        #: count only the counterpart's frames (those of a third node on the channel would
        #: balance frames still in flight); None on other buses (every frame counts)
        self.peer_tag = None
        if self._fast:
            bus.tag = ("cell", role)
            self.peer_tag = ("cell", "master" if self.drive_side else "drives")

    def stamp(self, dlc: int) -> float:
        """Bus time at which a frame of ``dlc`` bytes sent now ends [s]."""
        if not self.simulated():
            return time.time()
        start = self.bus_time if self.bus_time > self.floor else self.floor
        self.bus_time = start + NOMINAL_BITS[dlc] / self.bitrate
        return self.bus_time

    def send_message(self, can_id: int, data, remote: bool = False) -> None:
        if not self.bus:
            raise RuntimeError("Not connected to CAN bus")
        data = bytes(data)
        faults = self.simulation.faults
        if faults.active:
            if self._held:
                self._release_held()
            if self.drive_side and can_id & 0x780 and faults.silent(can_id & 0x7F):
                self.dropped += 1
                return
            verdict = faults.verdict(can_id)
            if verdict < 0:
                self.dropped += 1
                return
            if verdict > 0:
                base = max(self.bus_time, self.floor) if self.simulated() else time.time()
                due = base + verdict * self.period
                self._held.append((due, can_id, data))
                return
        self._transmit(can_id, data, remote)

    def send_frames(self, frames) -> None:
        """Send ``(can_id, data)`` 11-bit data frames in order, as :meth:`send_message` would,
        in one pass under one lock (the cyclic PDOs of a SYNC, a dozen a cycle)."""
        if self.simulation.faults.active or self.taps or not self._fast or not self.bus:
            for can_id, data in frames:
                self.send_message(can_id, data)
            return
        sim = self.simulation
        with self.send_lock:
            # stamp() of each frame in turn, and the bits counted, in one pass
            simulated = self.simulated()
            end = self.bus_time if self.bus_time > self.floor else self.floor
            stamps, bits, worst, bitrate = [], 0, 0, self.bitrate
            for _, data in frames:
                dlc = len(data)
                bits += NOMINAL_BITS[dlc]
                worst += WORST_BITS[dlc]
                if simulated:
                    end = end + NOMINAL_BITS[dlc] / bitrate
                    stamps.append(end)
                else:
                    stamps.append(time.time())
            if simulated and frames:
                self.bus_time = end
            self.bus.send_frames(frames, stamps)
            self.tx_frames += len(frames)
            self.tx_bits += bits
            self.tx_bits_worst += worst
            if self.drive_side:
                sim.drive_tx += len(frames)
            else:
                sim.master_tx += len(frames)

    def _transmit(self, can_id: int, data: bytes, remote: bool = False) -> None:
        dlc = len(data)
        stamp = self.stamp(dlc)
        msg = None
        if self.taps or remote or can_id > 0x7FF or not self._fast:
            msg = can.Message(timestamp=stamp, arbitration_id=can_id, data=data,
                              is_extended_id=can_id > 0x7FF, is_remote_frame=remote, is_rx=False,
                              check=False)
        with self.send_lock:
            if msg is None:
                self.bus.send_frame(can_id, data, stamp)
            else:
                # tapped before it leaves: an answer (an SDO response from a drive's thread) is
                # tapped after it, so a bus log has request and answer in the order of the wire
                for tap in self.taps:
                    tap(msg)
                narrow = self.transport_clock
                self.bus.send(msg if narrow is None else can.Message(
                    timestamp=narrow.wire(stamp), arbitration_id=can_id, data=data, is_extended_id=can_id > 0x7FF,
                    is_remote_frame=remote, is_rx=False, check=False))
            self.tx_frames += 1
            self.tx_bits += NOMINAL_BITS[dlc]
            self.tx_bits_worst += WORST_BITS[dlc]
            if self.drive_side:
                self.simulation.drive_tx += 1
            else:
                self.simulation.master_tx += 1

    def _release_held(self) -> None:
        now = max(self.bus_time, self.floor) if self.simulated() else time.time()
        due = [h for h in self._held if h[0] <= now]
        if due:
            self._held = [h for h in self._held if h[0] > now]
            for _, can_id, data in due:
                self._transmit(can_id, data)

    def connect(self) -> "CellNetwork":
        """Start receiving in python-can's Notifier thread."""
        if self.notifier is None:
            self.notifier = can.Notifier(self.bus, self.listeners, self.NOTIFIER_CYCLE)
        return self

    def stop_receiving(self) -> None:
        """Stop the Notifier thread: from now on the owner reads with :meth:`pump_until`."""
        if self.notifier is not None:
            self.notifier.stop(self.NOTIFIER_SHUTDOWN_TIMEOUT)
            self.notifier = None

    def pump_available(self) -> int:
        """Handle every frame already received, without waiting; returns how many."""
        receive = self.listeners[0].on_message_received
        count = 0
        if self._fast and not self.bus.filters:
            # our own queue: no per-frame recv() layers; what waits now is handled as one batch
            # (a cell bus's frames raw, as they were sent)
            batch = self.bus.take_frames()
            if batch:
                self.listeners[0].receive(batch)
            return len(batch)
        recv = self.bus.recv
        while (msg := recv(0.0)) is not None:
            receive(msg)
            count += 1
        return count

    def pump_until(self, done, timeout: float, poll: float | None = None) -> bool:
        """Receive and handle frames in the calling thread until ``done()`` (True) or
        ``timeout`` wall-clock seconds (False). Only while no Notifier runs.

        ``done`` may turn True without a frame arriving (the drives processed a frame and had
        nothing to answer), so reception waits at most ``poll`` (default ``POLL``) seconds at a
        time.
        """
        deadline = time.monotonic() + timeout
        receive = self.listeners[0].on_message_received
        recv = self.bus.recv
        poll = self.POLL if poll is None else poll
        while not done():
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return False
            msg = recv(poll if remaining > poll else remaining)
            if msg is not None:
                receive(msg)
        return True

    def disconnect(self) -> None:
        """Stop the receive thread and shut the bus down (idempotent)."""
        if self.notifier is not None:
            self.notifier.stop(self.NOTIFIER_SHUTDOWN_TIMEOUT)
            self.notifier = None
        if self.bus is not None:
            self.bus.shutdown()
            self.bus = None
