"""Writes to the drive's PDO communication and mapping objects, checked as CiA 301 requires.

A PDO's mapping changes only by the standard sequence: invalidate the PDO (bit 31 of the
COB-ID, sub 1 of 0x14xx/0x18xx), set the number of mapped objects (sub 0 of 0x16xx/0x1Axx) to
0, write the entries, write the number, validate the PDO again. Each wrong step is refused
with the abort code CiA 301 assigns it, and the drive keeps running on its old layout:

- mapping written while the PDO is valid, or an entry while sub 0 is not 0: 0x08000022
  (not in the present device state);
- an entry naming an object that does not exist: 0x06020000, a sub-index that does not:
  0x06090011; an object that cannot be mapped (not PDO-mappable, not writable for an RPDO,
  not readable for a TPDO): 0x06040041; a length that is not the object's: 0x06040043;
- a number of objects whose lengths exceed 8 bytes (or more than 8 entries): 0x06040042;
- a COB-ID changed while the PDO is valid, an extended or reserved COB-ID, a transmission type
  this drive does not serve (241-253): 0x06090030; inhibit time or SYNC start value changed
  while the PDO is valid: 0x08000022. Read-only sub-indices (sub 0 of the communication
  records) are refused by the SDO server itself (0x06010002).
"""

from __future__ import annotations

from canopen.objectdictionary import ODVariable
from canopen.sdo import SdoAbortedError

ABORT_NO_OBJECT = 0x06020000
ABORT_NO_SUB = 0x06090011
ABORT_NOT_MAPPABLE = 0x06040041
ABORT_TOO_LONG = 0x06040042
ABORT_INCOMPATIBLE = 0x06040043
ABORT_DEVICE_STATE = 0x08000022
ABORT_VALUE = 0x06090030
NOT_VALID = 0x80000000
MAX_ENTRIES = 8
MAX_BITS = 64
#: transmission types served: 0 acyclic synchronous, 1-240 every n-th SYNC, 254/255 event-driven
TRANSMISSION_TYPES = frozenset(range(0, 241)) | {254, 255}


def is_pdo_object(index: int) -> bool:
    return 0x1400 <= index <= 0x1BFF


def _comm_of(index: int) -> int:
    """The communication record of a mapping object (0x1600 -> 0x1400, 0x1A00 -> 0x1800)."""
    return index - 0x200 if 0x1600 <= index <= 0x17FF or 0x1A00 <= index <= 0x1BFF else index


def _valid(node, comm: int) -> bool:
    return not node.read_int(comm, 1) & NOT_VALID


def entry_bits(node, index: int, value: int) -> int:
    """Check one mapping entry ``value`` (index << 16 | sub << 8 | bits) of mapping object
    ``index``; its length in bits."""
    if value == 0:
        return 0
    obj, sub, bits = value >> 16, (value >> 8) & 0xFF, value & 0xFF
    od = node.object_dictionary
    if obj not in od:
        raise SdoAbortedError(ABORT_NO_OBJECT)
    entry = od[obj]
    if isinstance(entry, ODVariable):
        if sub != 0:
            raise SdoAbortedError(ABORT_NO_SUB)
    elif sub not in entry.subindices:
        raise SdoAbortedError(ABORT_NO_SUB)
    else:
        entry = entry.subindices[sub]
    receive = index < 0x1800
    if not entry.pdo_mappable or not (entry.writable if receive else entry.readable):
        raise SdoAbortedError(ABORT_NOT_MAPPABLE)
    if bits != len(entry) or bits not in (8, 16, 32):
        raise SdoAbortedError(ABORT_INCOMPATIBLE)
    return bits


def check_write(node, index: int, subindex: int, value: int) -> None:
    """Refuse a write to 0x1400-0x1BFF that CiA 301 does not allow now (SdoAbortedError)."""
    comm = _comm_of(index)
    if comm != index:                                  # a mapping object
        if _valid(node, comm):
            raise SdoAbortedError(ABORT_DEVICE_STATE)
        if subindex == 0:
            if value > MAX_ENTRIES:
                raise SdoAbortedError(ABORT_TOO_LONG)
            total = 0
            for k in range(1, value + 1):
                bits = entry_bits(node, index, node.read_int(index, k))
                if bits == 0:
                    raise SdoAbortedError(ABORT_INCOMPATIBLE)
                total += bits
            if total > MAX_BITS:
                raise SdoAbortedError(ABORT_TOO_LONG)
            return
        if node.read_int(index, 0) != 0:
            raise SdoAbortedError(ABORT_DEVICE_STATE)
        entry_bits(node, index, value)
        return
    valid = _valid(node, comm)
    if subindex == 1:
        if value & 0x20000000 or value & 0x1FFFF800:  # extended frames, bits beyond 11-bit ids
            raise SdoAbortedError(ABORT_VALUE)
        if valid and not value & NOT_VALID and value & 0x7FF != node.read_int(comm, 1) & 0x7FF:
            raise SdoAbortedError(ABORT_VALUE)
    elif subindex == 2:
        if value not in TRANSMISSION_TYPES:
            raise SdoAbortedError(ABORT_VALUE)
    elif subindex in (3, 6) and valid:
        raise SdoAbortedError(ABORT_DEVICE_STATE)
