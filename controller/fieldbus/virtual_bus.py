"""The cell's virtual CAN bus: python-can's ``virtual`` interface, cheaper per frame.

:class:`CellVirtualBus` is what :func:`controller.fieldbus.network.open_bus` opens for the
``virtual`` interface: frames copied without ``deepcopy``, a C-implemented receive queue, the
sender's timestamps kept (bus time, simulated in lockstep), and each side's frames tagged, so
that the other side of a simulation can tell its counterpart's frames from a third node's.

Between two cell buses the cyclic frames travel without a :class:`can.Message` each: a
:class:`CellVirtualBus` hands another one's receive queue (a :class:`FrameQueue`) the frames of a
send as one list of raw frames ``(timestamp, arbitration_id, data, channel)`` (data a bytearray
of its own), which :meth:`CellVirtualBus.take_frames` gives its owner as they are, and
:meth:`~CellVirtualBus.recv` (python-can's API: a Notifier, a tool) as Messages, one at a time.
Every other bus on the channel (a plain ``can.Bus(interface="virtual")``: a monitor, a logger, a
third-party tool) gets each frame as a complete Message, as before.
"""

from __future__ import annotations

import collections
import queue
import time

import can
from can.interfaces.virtual import VirtualBus
from can.interfaces.virtual import channels_lock as virtual_channels_lock


class _DataFrame(can.Message):
    """An 11-bit data frame as python-can's :class:`can.Message` holds it, built by setting each
    of its attributes (their values as ``Message(..., is_extended_id=False, dlc=len(data),
    check=False)`` sets them): the constructor's keyword handling costs more than twice as much,
    and the cycle sends some twenty frames. Used only while ``Message`` has exactly these
    attributes (:data:`_QUICK_FRAMES`); a python-can with others gets its own constructor."""

    __slots__ = ()

    def __init__(self, timestamp: float, arbitration_id: int, channel, data: bytes, is_rx: bool):
        self.timestamp = timestamp
        self.arbitration_id = arbitration_id
        self.is_extended_id = False
        self.is_remote_frame = False
        self.is_error_frame = False
        self.channel = channel
        self.is_fd = False
        self.is_rx = is_rx
        self.bitrate_switch = False
        self.error_state_indicator = False
        self.data = bytearray(data)
        self.dlc = len(data)


_QUICK_FRAMES = set(can.Message.__slots__) - {"__weakref__"} == {
    "timestamp", "arbitration_id", "is_extended_id", "is_remote_frame", "is_error_frame", "channel",
    "is_fd", "is_rx", "bitrate_switch", "error_state_indicator", "data", "dlc"}


class FrameQueue(queue.SimpleQueue):
    """The receive queue of a :class:`CellVirtualBus`: python-can Messages (from any sender on
    the channel) and lists of raw frames ``(timestamp, arbitration_id, data, channel)`` (from
    another cell bus: one list per send). A C-implemented queue, unbounded."""


def _message_frame(timestamp: float, arbitration_id: int, channel, data: bytes, is_rx: bool) -> can.Message:
    return can.Message(timestamp=timestamp, arbitration_id=arbitration_id, is_extended_id=False,
                       channel=channel, dlc=len(data), data=data, is_rx=is_rx, check=False)


class CellVirtualBus(VirtualBus):
    """python-can's virtual bus, cheaper per frame: frames are copied with the Message
    constructor (``deepcopy`` costs 7 us a frame), to another cell bus as raw frames (no Message:
    see the module), and the receive queue is a C-implemented :class:`FrameQueue` (unbounded:
    ``rx_queue_size`` is refused). Otherwise unchanged, and it interoperates with plain
    ``can.Bus(interface="virtual", channel=...)`` instances on the same channel (a monitor or
    logger of a test, a third-party tool).

    ``tag``: what its frames carry as their ``channel`` (the channel's name by default); a
    :class:`CellNetwork` tags its bus, so that the other side of a simulation can tell its
    counterpart's frames from a third node's.
    """

    tag = None

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self._check_if_open()
        timestamp = msg.timestamp if self.preserve_timestamps else time.time()
        data = bytes(msg.data)
        failed = False
        for bus_queue in self.channel:
            if bus_queue is self.queue and not self.receive_own_messages:
                continue
            copy = can.Message(timestamp=timestamp, arbitration_id=msg.arbitration_id,
                               is_extended_id=msg.is_extended_id, is_remote_frame=msg.is_remote_frame,
                               is_error_frame=msg.is_error_frame,
                               channel=self.channel_id if self.tag is None else self.tag,
                               dlc=msg.dlc, data=data, is_rx=bus_queue is not self.queue, check=False)
            try:
                bus_queue.put(copy, block=True, timeout=timeout)
            except queue.Full:
                failed = True
        if failed:
            raise can.CanOperationError("Could not send message to one or more recipients")


    def __init__(self, channel="channel-0", **kwargs):
        if kwargs.get("rx_queue_size"):
            raise ValueError("CellVirtualBus has an unbounded receive queue; rx_queue_size is not supported")
        super().__init__(channel=channel, **kwargs)
        # queue.SimpleQueue: the same put/get signature as queue.Queue, implemented in C
        simple = FrameQueue()
        #: raw frames of a list taken off the queue by recv() and not yet returned
        self._backlog: collections.deque = collections.deque()
        with virtual_channels_lock:
            self.channel[self.channel.index(self.queue)] = simple
        self.queue = simple

    def _next(self, timeout: float | None) -> can.Message | tuple | None:
        """The next frame waiting (a Message or a raw frame), waiting up to ``timeout`` [s]."""
        if self._backlog:
            return self._backlog.popleft()
        try:
            item = self.queue.get_nowait() if timeout == 0 else self.queue.get(timeout=timeout)
        except queue.Empty:
            return None
        if type(item) is list:                  # another cell bus's frames of one send
            self._backlog.extend(item)
            return self._backlog.popleft() if self._backlog else None
        return item

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        """python-can's receive hook (its ``recv`` filters what this returns)."""
        self._check_if_open()
        return as_message(self._next(timeout)), False

    def recv(self, timeout: float | None = None) -> can.Message | None:
        """python-can's ``recv``, without its per-frame debug log record (a few microseconds a
        frame, twenty frames a cycle on each side). With filters set, python-can's own."""
        if self.filters:
            return super().recv(timeout)
        self._check_if_open()
        return as_message(self._next(timeout))

    def take_frames(self) -> list:
        """Every frame waiting now, in order, without waiting (for the owner's own reception,
        which handles both kinds): Messages from plain python-can senders, raw frames
        ``(timestamp, arbitration_id, data, channel)`` from cell buses."""
        self._check_if_open()
        out = list(self._backlog)
        self._backlog.clear()
        q = self.queue
        take = q.get_nowait
        try:
            for _ in range(q.qsize()):
                item = take()
                if type(item) is list:
                    out.extend(item)
                else:
                    out.append(item)
        except queue.Empty:                     # (a receive thread took some meanwhile)
            pass
        return out

    def send_frame(self, arbitration_id: int, data: bytes, timestamp: float) -> None:
        """Send an 11-bit data frame without building a Message of our own first."""
        self.send_frames(((arbitration_id, data),), (timestamp,))

    def send_frames(self, frames, timestamps) -> None:
        """Send 11-bit data frames ``(arbitration_id, data)`` stamped ``timestamps``, in order
        (the cyclic PDOs of a SYNC: the checks and the recipients' list once for them all)."""
        self._check_if_open()
        if not self.preserve_timestamps:
            timestamps = [time.time()] * len(frames)
        channel_id = self.channel_id if self.tag is None else self.tag
        frame = _DataFrame if _QUICK_FRAMES else _message_frame
        failed = False
        for bus_queue in self.channel:
            is_rx = bus_queue is not self.queue
            if not (is_rx or self.receive_own_messages):
                continue
            if is_rx and type(bus_queue) is FrameQueue:     # another cell bus: raw, one list
                bus_queue.put([(timestamp, arbitration_id, bytearray(data), channel_id)
                               for (arbitration_id, data), timestamp in zip(frames, timestamps)])
                continue
            for (arbitration_id, data), timestamp in zip(frames, timestamps):
                try:
                    bus_queue.put(frame(timestamp, arbitration_id, channel_id, data, is_rx), block=True)
                except queue.Full:
                    failed = True
        if failed:
            raise can.CanOperationError("Could not send message to one or more recipients")


def as_message(frame) -> can.Message | None:
    """``frame`` as a python-can Message: a raw frame ``(timestamp, arbitration_id, data,
    channel)`` of a cell bus (received: ``is_rx``) built into one; a Message or None as it is."""
    if type(frame) is not tuple:
        return frame
    timestamp, arbitration_id, data, channel = frame
    return (_DataFrame if _QUICK_FRAMES else _message_frame)(timestamp, arbitration_id, channel, data, True)
