"""The CiA 301 side of the emulated drive: NMT, node and life guarding, store/restore parameters.

A mixin of :class:`~controller.drives.emulated_drive.EmulatedDrive` (a canopen ``LocalNode``): NMT commands
are applied by the drive set on bus time; node guarding answers RTR frames on 0x700 + id with the
toggle bit and the NMT state (while no heartbeat is configured, CiA 301); a guarding master that
goes quiet for the life time 0x100C x 0x100D makes an enabled drive fault with 0x8130
(:mod:`controller.drives.drive_watchdogs`); 0x1010 /
0x1011 store and forget parameters in the drive's file (:mod:`controller.drives.storage`).
"""

from __future__ import annotations

import logging

from canopen.nmt import NMT_STATES
from canopen.sdo import SdoAbortedError

from controller.drives.storage import GROUPS, LOAD, SAVE, storable

logger = logging.getLogger(__name__)

ABORT_NO_OBJECT = 0x06020000  # the object does not exist in the dictionary
ABORT_NO_SUB = 0x06090011     # the sub-index does not exist
ABORT_SIGNATURE = 0x08000020  # data cannot be transferred or stored (wrong signature)
ABORT_HARDWARE = 0x06060000   # access failed due to a hardware error (the file)


class NetworkManagement:
    """NMT, guarding and parameter storage of an EmulatedDrive."""

    def parameter_command(self, index: int, subindex: int, value) -> None:
        """A write to 0x1010 (store, signature "save") or 0x1011 (restore defaults, "load")."""
        if subindex not in GROUPS:
            raise SdoAbortedError(ABORT_NO_SUB)
        if value != (SAVE if index == 0x1010 else LOAD):
            raise SdoAbortedError(ABORT_SIGNATURE)
        try:
            if index == 0x1010:
                self._store(subindex)
            else:
                self.parameters.forget(subindex)
        except OSError as exc:
            logger.error("node %d: cannot store parameters in %s: %s", self.id, self.parameters.path, exc)
            raise SdoAbortedError(ABORT_HARDWARE) from exc

    def _load_stored(self, communication_only: bool) -> None:
        """Stored parameters over the factory values (skipping any the EDS no longer has)."""
        for (index, sub), raw in self.parameters.load().items():
            if communication_only and not 0x1000 <= index < 0x2000:
                continue
            try:
                od = self.variable(index, sub)
            except SdoAbortedError:
                continue
            if storable(index) and od.writable and len(raw) * 8 == len(od):
                self.data_store.setdefault(index, {})[sub] = raw

    def _store(self, group: int) -> None:
        values = {}
        for index, subs in self.data_store.items():
            if not storable(index):
                continue
            for sub, raw in subs.items():
                try:
                    if self.variable(index, sub).writable:
                        values[(index, sub)] = bytes(raw)
                except SdoAbortedError:
                    continue
        self.parameters.save(values, group)

    def nmt_command(self, command: int, timestamp: float) -> bool:
        """Apply an NMT command addressed to this node; True if a boot-up is due."""
        if command in (129, 130):
            self._set_nmt(0)                   # initialising, then boot-up in pre-operational
            self.power_on(communication_only=command == 130)
            return True
        if command == 1:
            self.image.build()
            self._set_nmt(5)
        elif command == 2:
            self._set_nmt(4)
        elif command == 128:
            self._set_nmt(127)
        return False

    @property
    def nmt_state(self) -> int:
        """The drive's NMT state code (0 boot-up/initialising, 4 stopped, 5 operational, 127
        pre-operational). The drive keeps it itself: canopen's NmtSlave is its NMT command
        listener, not its store."""
        return self._nmt_code

    def enter_nmt(self, code: int) -> None:
        """The drive changes its NMT state itself (error behaviour 0x1029)."""
        self._set_nmt(code)

    def _set_nmt(self, code: int) -> None:
        old, self._nmt_code = self.nmt_state, code
        if old != code and self.observer is not None:
            self.observer(self, "nmt", NMT_STATES.get(old, str(old)), NMT_STATES[code])

    def on_guard_request(self, timestamp: float) -> None:
        """Node guarding (RTR on 0x700 + id): answer with the toggle bit and the NMT state,
        while no heartbeat is configured (CiA 301: heartbeat and node guarding exclude each
        other)."""
        if self.heartbeat_time > 0 or self.drive_set is None:
            return
        with self.drive_set.lock:
            toggle = self.watchdogs.on_guard_request(timestamp)
            self.network.send_message(0x700 + self.id, bytes([toggle | self.nmt_state]))
