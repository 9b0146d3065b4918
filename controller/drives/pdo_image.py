"""The drive's PDO image: its RPDO and TPDO layouts, the RPDOs waiting for SYNC, the TPDOs it sends.

One part of an :class:`~controller.drives.emulated_drive.EmulatedDrive`. The layouts are read
from the mapping objects (0x1400-0x1BFF) into :class:`~controller.drives.pdo_codec.PdoCodec` s
on NMT start (or on first use after a mapping changed); RPDOs received are kept until the next
SYNC latches them; at SYNC the drive set collects every drive's TPDOs and sends them at once.
"""

from __future__ import annotations

from controller.drives.cia402_modes import SUPPORTED_MODES
from controller.drives.pdo_codec import PdoCodec


class PdoImage:
    """RPDO/TPDO codecs and the RPDOs pending until SYNC of one drive."""

    def __init__(self, node):
        self.node = node
        self.pending: dict[int, bytes] = {}
        self.rpdo_codecs: list[PdoCodec] = []
        self.tpdo_codecs: list[PdoCodec] = []
        self.valid = False
        self.rpdo_ids = {0x200 + node.id}      # the drive set subscribes RPDO 1's default COB-ID

    def reset(self) -> None:
        """Power-up or reset communication: the layouts are read again at the next use."""
        self.pending = {}
        self.rpdo_codecs = []
        self.tpdo_codecs = []
        self.valid = False

    def invalidate(self) -> None:
        """A mapping or communication object changed."""
        self.valid = False

    def build(self) -> None:
        """Read the PDO mapping objects into struct layouts (on NMT start or on first use)."""
        node = self.node
        self.rpdo_codecs = [c for c in (PdoCodec.read(node, 0x1400 + n, 0x1600 + n) for n in range(4)) if c]
        self.tpdo_codecs = [c for c in (PdoCodec.read(node, 0x1800 + n, 0x1A00 + n) for n in range(4)) if c]
        self.valid = True
        if node.network is not None:           # receive RPDOs on whatever COB-IDs they were given
            for codec in self.rpdo_codecs:
                if codec.cob_id not in self.rpdo_ids:
                    self.rpdo_ids.add(codec.cob_id)
                    node.network.subscribe(codec.cob_id, node.on_rpdo)

    def receive(self, can_id: int, data) -> None:
        self.pending[can_id] = bytes(data)

    def apply_pending(self, now: float) -> bool:
        """At SYNC: apply the RPDOs received since the last one; whether there were any."""
        if not self.pending:
            return False
        node = self.node
        pending, self.pending = self.pending, {}
        servo = node.servo
        for codec in self.rpdo_codecs:
            data = pending.get(codec.cob_id)
            if data is None:
                continue
            if len(data) != codec.struct.size:
                continue
            for (index, sub), value, (start, end) in zip(codec.objects, codec.struct.unpack(data), codec.spans):
                if index == 0x6040:
                    node.power.apply_controlword(value, now)
                elif index == 0x607A:
                    servo.target = value
                elif index == 0x6060:
                    if value in SUPPORTED_MODES:
                        servo.set_mode(value)
                else:   # the raw value as write_int would encode it (same width and sign)
                    node.data_store.setdefault(index, {})[sub] = data[start:end]
        return True

    def tpdo_frames(self, out: list) -> None:
        """Append this SYNC's TPDOs as ``(cob_id, data)`` to ``out`` (none unless OPERATIONAL)."""
        node = self.node
        if node.nmt_state != 5:
            return
        for codec in self.tpdo_codecs:
            if codec.getter is not None:
                values = codec.getter(node)
            else:
                values = [codec.value_of(node, i, s) for i, s in codec.objects]
            out.append((codec.cob_id, codec.struct.pack(*values)))
