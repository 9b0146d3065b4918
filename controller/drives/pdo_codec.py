"""PDO layouts of the emulated drive, read from its mapping objects (0x14xx-0x1Bxx).

One :class:`PdoCodec` per enabled PDO: its COB-ID, the mapped objects and a ``struct`` that
packs or unpacks the frame in one call; objects the drive keeps as attributes (statusword,
actual values) are read by one ``attrgetter`` call for the TPDOs of the SYNC path.
"""

from __future__ import annotations

import operator
import struct

import canopen
from canopen.sdo import SdoAbortedError

_STRUCT_CODES = {(8, False): "B", (16, False): "H", (32, False): "I",
                 (8, True): "b", (16, True): "h", (32, True): "i"}
_SIGNED = canopen.objectdictionary.SIGNED_TYPES
_ABORT_MAPPING = 0x06040041  # object cannot be mapped to the PDO
_ABORT_LENGTH = 0x06040042   # the objects exceed the PDO's 8 bytes
#: Objects the drive keeps in its parts' attributes (dotted paths from the drive), not in its data store.
ATTRIBUTES = {0x1001: "errors.register", 0x603F: "errors.code", 0x6041: "power.statusword",
              0x6061: "servo.mode", 0x6062: "servo.demand_position", 0x6064: "servo.position",
              0x606C: "servo.velocity", 0x6077: "servo.torque", 0x6078: "servo.current",
              0x60F4: "servo.following_error", 0x60FD: "digital_inputs", 0x6063: "servo.position",
              0x606B: "servo.velocity_demand", 0x6074: "servo.torque_command"}
#: Their getters: ``GETTERS[index](drive)``.
GETTERS = {index: operator.attrgetter(path) for index, path in ATTRIBUTES.items()}


class PdoCodec:
    """The layout of one PDO read from the drive's mapping objects: struct format and objects."""

    def __init__(self, cob_id: int, entries: list[tuple[int, int, str]], transmission: int = 1,
                 inhibit: float = 0.0, event_timer: float = 0.0):
        self.cob_id = cob_id
        #: 0 acyclic synchronous, 1-240 every n-th SYNC, 254/255 event-driven (CiA 301)
        self.transmission = transmission
        self.inhibit = inhibit            # [s] shortest time between two event-driven TPDOs
        self.event_timer = event_timer    # [s] an event-driven TPDO at least this often (0: never)
        self.syncs_left = transmission if 1 <= transmission <= 240 else 1
        self.last_data: bytes | None = None   # what it sent last (TPDO), and when [s]
        self.last_sent: float | None = None
        self.pending = False              # data changed while the inhibit time ran
        self.objects = [(index, sub) for index, sub, _ in entries]
        self.struct = struct.Struct("<" + "".join(code for _, _, code in entries))
        # where each object's bytes sit in the frame: a PDO carries the objects' little-endian
        # raw values, so an RPDO's object is stored as its slice of the frame (no re-encoding)
        self.spans = []
        start = 0
        for _, _, code in entries:
            end = start + struct.calcsize("<" + code)
            self.spans.append((start, end))
            start = end
        live = [ATTRIBUTES.get(index) for index, _ in self.objects]
        # Objects with a live attribute are read in one call; others from the data store.
        self.getter = operator.attrgetter(*live) if live and all(live) else None
        if self.getter is not None and len(live) == 1:
            single = self.getter
            self.getter = lambda node: (single(node),)

    @staticmethod
    def value_of(node, index: int, sub: int) -> int:
        """The present value of a mapped object: a live attribute, or the data store's."""
        getter = GETTERS.get(index)
        return getter(node) if getter is not None else node.read_int(index, sub)

    @property
    def event_driven(self) -> bool:
        return self.transmission >= 254

    @classmethod
    def read(cls, node: "EmulatedDrive", comm: int, mapping: int) -> "PdoCodec | None":
        """From 0x14xx/0x18xx and 0x16xx/0x1Axx of ``node``; None if the PDO is disabled.

        A layout the drive cannot use (parameters stored by an older version) raises
        SdoAbortedError; the writes that lead to one are refused (:mod:`controller.drives.pdo_config`).
        """
        cob = node.read_int(comm, 1)
        if cob & 0x80000000:
            return None
        entries = []
        for k in range(1, node.read_int(mapping, 0) + 1):
            value = node.read_int(mapping, k)
            index, sub, bits = value >> 16, (value >> 8) & 0xFF, value & 0xFF
            od = node.object_dictionary.get_variable(index, sub)
            if od is None:
                raise SdoAbortedError(_ABORT_MAPPING)
            code = _STRUCT_CODES.get((bits, od.data_type in _SIGNED))
            if code is None or len(od) != bits:
                raise SdoAbortedError(_ABORT_MAPPING)
            entries.append((index, sub, code))
        if struct.calcsize("<" + "".join(code for _, _, code in entries)) > 8:
            raise SdoAbortedError(_ABORT_LENGTH)
        record = node.object_dictionary[comm]
        transmission = node.read_int(comm, 2)
        inhibit = node.read_int(comm, 3) * 100e-6 if 3 in record.subindices else 0.0
        event_timer = node.read_int(comm, 5) / 1000.0 if 5 in record.subindices else 0.0
        return cls(cob & 0x7FF, entries, transmission, inhibit, event_timer)
