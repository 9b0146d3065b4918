"""socketcand's ASCII protocol: cutting a TCP byte stream into elements, parsing the commands a
client sends, formatting the frames the server sends.

The protocol (linux-can/socketcand, ``doc/protocol.md``) is a stream of elements ``< ... >``
with no line ends. What python-can's ``socketcand`` client (``can.interfaces.socketcand``)
sends and expects, and what this module therefore keeps exactly:

- the server greets with ``< hi >``; the client sends ``< open NAME >`` then ``< rawmode >``,
  each answered ``< ok >`` (the client compares each answer, read with one ``recv``, with the
  whole expected string);
- ``< send ID LEN B0 B1 ... >``: an 8-digit ID is an extended (29-bit) one, else standard;
  LEN 0..8, each data byte one or two hex digits (the client writes them unpadded, ``1 f1``);
- ``< frame ID SECS.USECS DATA >``: ID as exactly 3 hex digits (standard) or 8 (extended: the
  client tells them apart by the length), DATA the bytes as one run of hex digits (the client
  reads them as one token), so a frame without data ends in two spaces: ``< frame 080 1.000000  >``;
- ``< error ... >`` carries an error frame (``< error CLASS SECS.USECS >``) or, as socketcand
  answers a command it cannot carry out, a message (``< error unknown command >``).

Functions here are pure (bytes in, bytes or :class:`can.Message` out); a malformed element
raises :class:`~controller.errors.BridgeError` with a message fit to send back.
"""

from __future__ import annotations

import math
import re

import can

from controller.errors import BridgeError, BusConfigError

#: The longest element accepted, ``<`` to ``>`` [characters]. A ``send`` of 8 bytes with an
#: extended ID and two-digit bytes takes 45; python-can's client discards more than 200 too.
MAX_ELEMENT = 200
#: socketcand's limit on a bus name (a Linux interface name) [characters].
MAX_BUS_NAME = 16
#: Timestamps sent are in [0, TIME_LIMIT) s: socketcand's ``seconds.useconds`` come from a
#: ``struct timeval``; 2**32 s keeps them within an unsigned 32-bit second count.
TIME_LIMIT = 2.0 ** 32

_BUS_NAME = re.compile(r"[A-Za-z0-9_.:-]{1,%d}" % MAX_BUS_NAME)
_HEX = re.compile(r"[0-9A-Fa-f]+")
_PRINTABLE = re.compile(rb"[\x20-\x7e]*")

OK = b"< ok >"
HI = b"< hi >"
ECHO = b"< echo >"


def check_bus_name(name: str) -> str:
    """``name`` if clients can open it (``< open NAME >``), else a BusConfigError saying why."""
    if not isinstance(name, str) or not _BUS_NAME.fullmatch(name):
        raise BusConfigError(
            f"bus name {name!r}: socketcand serves names of 1 to {MAX_BUS_NAME} letters, digits or "
            "'_.:-' (a Linux interface name such as vcan0): give a shorter name, e.g. --channel drives")
    return name


def error_element(text: str) -> bytes:
    """``< error TEXT >`` with TEXT cut to fit an element and kept clear of ``<`` and ``>``."""
    clean = re.sub(r"[^\x20-\x7e]|[<>]", "?", " ".join(text.split()))
    room = MAX_ELEMENT - len("< error  >")
    if len(clean) > room:
        clean = clean[:room - 3] + "..."
    return f"< error {clean} >".encode("ascii")


class ElementReader:
    """Cuts a client's byte stream into elements ``< ... >``, each at most ``limit`` bytes.

    :meth:`feed` returns, in order, the complete elements (``bytes``) and, for each stretch of
    text outside an element and each element over the limit, a :class:`BridgeError`. Buffered
    data never exceeds ``limit`` bytes: an over-long element is reported once and skipped up to
    its ``>``; each call's work is linear in the data fed.
    """

    def __init__(self, limit: int = MAX_ELEMENT):
        self.limit = limit
        self._buffer = bytearray()
        self._skipping = False     # inside an over-long element, dropping up to its '>'

    def feed(self, data: bytes) -> list:
        buf = self._buffer
        buf += data
        out: list = []
        pos, end_of = 0, len(buf)
        while pos < end_of:
            if self._skipping:
                close = buf.find(b">", pos)
                if close < 0:
                    pos = end_of
                    break
                pos, self._skipping = close + 1, False
                continue
            start = buf.find(b"<", pos)
            stray = buf[pos:start if start >= 0 else end_of]
            if stray.strip():
                out.append(BridgeError(f"{len(stray.strip())} characters outside an element "
                                       "(each command is enclosed in angle brackets)"))
            if start < 0:
                pos = end_of
                break
            close = buf.find(b">", start)
            if close < 0:
                if end_of - start > self.limit:
                    out.append(self._too_long())
                    self._skipping = True
                    pos = end_of
                else:
                    pos = start
                break
            if close - start + 1 > self.limit:
                out.append(self._too_long())
            else:
                out.append(bytes(buf[start:close + 1]))
            pos = close + 1
        del buf[:pos]
        return out

    def _too_long(self) -> BridgeError:
        return BridgeError(f"element longer than {self.limit} characters, ignored")


def split_element(element: bytes) -> tuple[str, list[str]]:
    """``b"< send 123 1 ff >"`` -> ``("send", ["123", "1", "ff"])``."""
    if not _PRINTABLE.fullmatch(element):
        raise BridgeError("element with characters other than printable ASCII")
    inner = element[1:-1]
    if b"<" in inner:
        raise BridgeError("'<' inside an element: each element ends with '>' before the next '<'")
    words = inner.decode("ascii").split()
    if not words:
        raise BridgeError("empty element < >")
    return words[0], words[1:]


def _can_id(text: str) -> tuple[int, bool]:
    """socketcand's rule: 8 hex digits make an extended ID, fewer a standard one."""
    if not _HEX.fullmatch(text) or len(text) > 8:
        raise BridgeError(f"CAN ID {text!r}: 1 to 3 hex digits (standard) or 8 (extended)")
    value = int(text, 16)
    extended = len(text) == 8
    if extended and value > 0x1FFFFFFF:
        raise BridgeError(f"CAN ID {text}: an extended ID is at most 1FFFFFFF")
    if not extended and value > 0x7FF:
        raise BridgeError(f"CAN ID {text}: a standard ID is at most 7FF (write 8 digits for an extended ID)")
    return value, extended


def _length(text: str) -> int:
    if not text.isdigit() or int(text) > 8:
        raise BridgeError(f"length {text!r}: 0 to 8 bytes (CAN FD is not served)")
    return int(text)


def parse_send(args: list[str], timestamp: float) -> can.Message:
    """``send ID LEN [B]*`` -> the data frame, stamped ``timestamp`` [s]."""
    if len(args) < 2:
        raise BridgeError("send needs an ID and a length: < send ID LEN B0 B1 ... >")
    can_id, extended = _can_id(args[0])
    length = _length(args[1])
    data = args[2:]
    if len(data) != length:
        raise BridgeError(f"send {args[0]}: length {length} but {len(data)} data bytes")
    values = bytearray()
    for byte in data:
        if not _HEX.fullmatch(byte) or len(byte) > 2:
            raise BridgeError(f"send {args[0]}: data byte {byte!r} is not one or two hex digits")
        values.append(int(byte, 16))
    return can.Message(timestamp=timestamp, arbitration_id=can_id, is_extended_id=extended,
                       data=values, dlc=length, check=False)


def parse_sendrtr(args: list[str], timestamp: float) -> can.Message:
    """``sendrtr ID LEN`` -> the remote frame (a node-guarding request, for one)."""
    if len(args) != 2:
        raise BridgeError("sendrtr needs an ID and a length: < sendrtr ID LEN >")
    can_id, extended = _can_id(args[0])
    return can.Message(timestamp=timestamp, arbitration_id=can_id, is_extended_id=extended,
                       is_remote_frame=True, dlc=_length(args[1]), check=False)


def wire_time(timestamp: float, now: float) -> float:
    """The time to send for a frame stamped ``timestamp``: itself where the protocol can carry
    it (finite, in [0, TIME_LIMIT) s), else ``now`` (the bridge's clock) [s]."""
    if math.isfinite(timestamp) and 0.0 <= timestamp < TIME_LIMIT:
        return timestamp
    return now


def _stamp(t: float) -> str:
    usecs = round(t * 1e6)
    return f"{usecs // 1_000_000}.{usecs % 1_000_000:06d}"


def format_frame(msg: can.Message, t: float) -> bytes | None:
    """The element for a frame received at ``t`` (already through :func:`wire_time`), or None
    for a frame the protocol's classic CAN cannot carry (CAN FD, more than 8 bytes)."""
    can_id = f"{msg.arbitration_id & 0x1FFFFFFF:08X}" if msg.is_extended_id else f"{msg.arbitration_id & 0x7FF:03X}"
    if msg.is_error_frame:
        return f"< error {msg.arbitration_id & 0x1FFFFFFF:03X} {_stamp(t)} >".encode("ascii")
    if msg.is_fd or len(msg.data) > 8 or msg.dlc > 8:
        return None
    if msg.is_remote_frame:
        return f"< rtr {can_id} {_stamp(t)} {msg.dlc} >".encode("ascii")
    return f"< frame {can_id} {_stamp(t)} {bytes(msg.data).hex().upper()} >".encode("ascii")
