"""The drive's PDO image: its RPDO and TPDO layouts, how each is transmitted, what waits for SYNC.

One part of an :class:`~controller.drives.emulated_drive.EmulatedDrive`. The layouts are read
from the mapping objects (0x1400-0x1BFF) into :class:`~controller.drives.pdo_codec.PdoCodec` s
on NMT start (or on first use after a mapping changed). PDOs live only in OPERATIONAL: an RPDO
received in any other state is dropped, no TPDO is sent. By transmission type (CiA 301):

- RPDO 0-240: kept until the next SYNC latches it; 254/255: applied on receipt;
- TPDO 1-240: sent at every n-th SYNC; 0: at a SYNC after its data changed; 254/255: when its
  data changes (checked each drive cycle that anything can change it: an axis step, a frame),
  no sooner than the inhibit time 0x18xx:3 after the last one, and at least every event timer
  0x18xx:5 [ms] when that is not 0.
"""

from __future__ import annotations

import logging

from canopen.sdo import SdoAbortedError

from controller.drives.cia402_modes import SUPPORTED_MODES
from controller.drives.pdo_codec import PdoCodec

logger = logging.getLogger(__name__)
OPERATIONAL = 5


class PdoImage:
    """RPDO/TPDO codecs, the RPDOs pending until SYNC and the TPDO timers of one drive."""

    def __init__(self, node):
        self.node = node
        self.pending: dict[int, bytes] = {}
        self.rpdo_codecs: list[PdoCodec] = []
        self.tpdo_codecs: list[PdoCodec] = []
        self.sync_tpdos: list[PdoCodec] = []     # types 0-240
        self.event_tpdos: list[PdoCodec] = []    # types 254/255
        self.rpdo_by_cob: dict[int, PdoCodec] = {}
        self.valid = False
        self.received = False                    # an RPDO took effect since the last SYNC
        self.rpdo_ids = {0x200 + node.id}      # the drive set subscribes RPDO 1's default COB-ID

    def reset(self) -> None:
        """Power-up or reset communication: the layouts are read again at the next use."""
        self.pending = {}
        self.rpdo_codecs = []
        self.tpdo_codecs = []
        self.sync_tpdos = []
        self.event_tpdos = []
        self.rpdo_by_cob = {}
        self.valid = False
        self.received = False
        if self.node.drive_set is not None:
            self.node.drive_set.cycle.layouts_changed()

    def invalidate(self) -> None:
        """A mapping or communication object changed."""
        self.valid = False

    def _read(self, comm: int, mapping: int) -> PdoCodec | None:
        try:
            return PdoCodec.read(self.node, comm, mapping)
        except SdoAbortedError as exc:          # a stored layout this drive cannot use
            logger.warning("node %d: PDO 0x%04X disabled, its mapping 0x%04X is invalid (0x%08X)",
                           self.node.id, comm, mapping, exc.code)
            return None

    def build(self) -> None:
        """Read the PDO mapping objects into struct layouts (on NMT start or on first use)."""
        node = self.node
        self.rpdo_codecs = [c for c in (self._read(0x1400 + n, 0x1600 + n) for n in range(4)) if c]
        self.tpdo_codecs = [c for c in (self._read(0x1800 + n, 0x1A00 + n) for n in range(4)) if c]
        self.sync_tpdos = [c for c in self.tpdo_codecs if not c.event_driven]
        self.event_tpdos = [c for c in self.tpdo_codecs if c.event_driven]
        self.rpdo_by_cob = {c.cob_id: c for c in self.rpdo_codecs}
        self.valid = True
        if node.drive_set is not None:
            node.drive_set.cycle.layouts_changed()
        if node.network is not None:           # receive RPDOs on whatever COB-IDs they were given
            for codec in self.rpdo_codecs:
                if codec.cob_id not in self.rpdo_ids:
                    self.rpdo_ids.add(codec.cob_id)
                    node.network.subscribe(codec.cob_id, node.on_rpdo)

    # --- RPDOs -------------------------------------------------------------------------------

    def receive(self, can_id: int, data, now: float) -> None:
        """An RPDO frame: dropped unless OPERATIONAL; applied now (254/255) or at the next SYNC."""
        if self.node.nmt_state != OPERATIONAL:
            return
        if not self.valid:
            self.build()
        codec = self.rpdo_by_cob.get(can_id)
        if codec is not None and codec.event_driven:
            self.apply(codec, bytes(data), now)
            self.received = True
        else:
            self.pending[can_id] = bytes(data)

    def apply_pending(self, now: float) -> bool:
        """At SYNC: apply the RPDOs received since the last one; whether any took effect."""
        received, self.received = self.received or bool(self.pending), False
        if not self.pending:
            return received
        pending, self.pending = self.pending, {}
        for codec in self.rpdo_codecs:
            data = pending.get(codec.cob_id)
            if data is not None:
                self.apply(codec, data, now)
        return received

    def apply(self, codec: PdoCodec, data: bytes, now: float) -> None:
        """One RPDO's objects take effect (a frame of the wrong length is ignored)."""
        if len(data) != codec.struct.size:
            return
        node = self.node
        servo = node.servo
        controlword = None        # applied last: a new set-point bit takes the frame's target
        for (index, sub), value, (start, end) in zip(codec.objects, codec.struct.unpack(data), codec.spans):
            if index == 0x6040:
                controlword = value
            elif index == 0x607A:
                servo.target = value
            elif index == 0x6060:
                if value in SUPPORTED_MODES:
                    servo.set_mode(value)
            else:   # the raw value as write_int would encode it (same width and sign)
                store = node.data_store.get(index)
                if store is None:
                    store = node.data_store[index] = {}
                store[sub] = data[start:end]
        if controlword is not None:
            node.power.apply_controlword(controlword, now)

    # --- TPDOs -------------------------------------------------------------------------------

    def _pack(self, codec: PdoCodec) -> bytes:
        node = self.node
        if codec.getter is not None:
            values = codec.getter(node)
        else:
            values = [codec.value_of(node, i, s) for i, s in codec.objects]
        return codec.struct.pack(*values)

    def tpdo_frames(self, out: list) -> None:
        """Append this SYNC's TPDOs as ``(cob_id, data)`` to ``out`` (none unless OPERATIONAL)."""
        node = self.node
        if node.nmt_state != OPERATIONAL:
            return
        for codec in self.sync_tpdos:
            every = codec.transmission
            if every == 1 and codec.getter is not None:      # the common case, inline
                out.append((codec.cob_id, codec.struct.pack(*codec.getter(node))))
            elif every == 1:
                out.append((codec.cob_id, self._pack(codec)))
            elif every == 0:                     # acyclic synchronous: at a SYNC after a change
                data = self._pack(codec)
                if data != codec.last_data:
                    codec.last_data = data
                    out.append((codec.cob_id, data))
            else:
                codec.syncs_left -= 1
                if codec.syncs_left <= 0:
                    codec.syncs_left = every
                    out.append((codec.cob_id, self._pack(codec)))

    def event_frames(self, now: float, out: list) -> None:
        """Append the event-driven TPDOs due at ``now``: changed data (after the inhibit time)
        or an event timer run out."""
        if self.node.nmt_state != OPERATIONAL:
            return
        for codec in self.event_tpdos:
            data = self._pack(codec)
            last = codec.last_sent
            changed = data != codec.last_data or codec.pending
            timed_out = codec.event_timer > 0 and last is not None and now >= last + codec.event_timer
            if not (changed or timed_out):
                continue
            if last is not None and codec.inhibit > 0 and now < last + codec.inhibit:
                codec.pending = changed
                continue
            codec.last_data, codec.last_sent, codec.pending = data, now, False
            out.append((codec.cob_id, data))

    def event_due(self) -> float | None:
        """When an event-driven TPDO is next due without a change (event timer, inhibit time
        ending with a change pending); None if none."""
        due = None
        for codec in self.event_tpdos:
            last = codec.last_sent
            if last is None:
                continue
            if codec.pending and codec.inhibit > 0:
                at = last + codec.inhibit
                due = at if due is None or at < due else due
            if codec.event_timer > 0:
                at = last + codec.event_timer
                due = at if due is None or at < due else due
        return due
