"""One emulated CiA 402 servo drive: a canopen LocalNode with its power state machine and CSP.

The drive answers every object of its EDS over SDO (live values such as the statusword are read
through a read callback), and a controlword written by SDO walks the state machine exactly as
one received in RPDO 1 does. What happens at SYNC (latch RPDOs, step the axis, send TPDOs) is
run by the :class:`~controller.bus.drives.DriveSet` for all six drives together, which calls the
methods below in order: :meth:`latch`, :meth:`demand`, then :meth:`settle` with the axis model's
new state, then :meth:`send_tpdos`.
"""

from __future__ import annotations

import math
import operator
import struct
from pathlib import Path

import canopen
from canopen.sdo import SdoAbortedError

from controller.bus import cia402 as sm
from controller.bus.feedback import emcy_meaning

EDS_PATH = Path(__file__).with_name("sr4c_drive.eds")
CSP_MODE = 8

_STRUCT_CODES = {(8, False): "B", (16, False): "H", (32, False): "I",
                 (8, True): "b", (16, True): "h", (32, True): "i"}
_SIGNED = canopen.objectdictionary.SIGNED_TYPES
_ABORT_VALUE_RANGE = 0x06090030
_ABORT_MAPPING = 0x06040041  # object cannot be mapped to the PDO
_ATTRIBUTES = {0x1001: "error_register", 0x603F: "error_code", 0x6041: "statusword", 0x6061: "mode",
               0x6062: "demand_position", 0x6064: "position", 0x606C: "velocity", 0x6077: "torque",
               0x60F4: "following_error"}
_ERROR_REGISTER = {0x2: 0x03, 0x7: 0x81, 0x8: 0x11}  # by the code's first hex digit: generic + class bit


class PdoCodec:
    """The layout of one PDO read from the drive's mapping objects: struct format and objects."""

    def __init__(self, cob_id: int, entries: list[tuple[int, int, bool]]):
        self.cob_id = cob_id
        self.objects = [(index, sub) for index, sub, _ in entries]
        self.struct = struct.Struct("<" + "".join(code for _, _, code in entries))
        live = [_ATTRIBUTES.get(index) for index, _ in self.objects]
        # Objects with a live attribute are read in one call; others from the data store.
        self.getter = operator.attrgetter(*live) if live and all(live) else None
        if self.getter is not None and len(live) == 1:
            single = self.getter
            self.getter = lambda node: (single(node),)

    @classmethod
    def read(cls, node: "EmulatedDrive", comm: int, mapping: int) -> "PdoCodec | None":
        """From 0x14xx/0x18xx and 0x16xx/0x1Axx of ``node``; None if the PDO is disabled."""
        cob = node.read_int(comm, 1)
        if cob & 0x80000000:
            return None
        entries = []
        for k in range(1, node.read_int(mapping, 0) + 1):
            value = node.read_int(mapping, k)
            index, sub, bits = value >> 16, (value >> 8) & 0xFF, value & 0xFF
            od = node._find_object(index, sub)
            code = _STRUCT_CODES.get((bits, od.data_type in _SIGNED))
            if code is None or len(od) != bits:
                raise SdoAbortedError(_ABORT_MAPPING)
            entries.append((index, sub, code))
        return cls(cob & 0x7FF, entries)


class EmulatedDrive(canopen.LocalNode):
    """A CiA 402 drive in cyclic synchronous position mode (0x6060 = 8).

    Parameters
    ----------
    node_id : int
    axis_index : int
        0-based index of its axis in the drive set's axis bank.
    object_dictionary : canopen.ObjectDictionary
    factory : dict
        ``{(index, subindex): value}`` this axis powers up with (encoder resolution, gear,
        limits...), applied on power-up and on NMT reset node.
    increments_per_rad : float
        From the mechanics: encoder increments x gear ratio / 2 pi.
    """

    def __init__(self, node_id: int, axis_index: int, object_dictionary, factory: dict,
                 increments_per_rad: float):
        super().__init__(node_id, object_dictionary)
        # NMT and the heartbeat are run by the drive set on bus time, not by wall-clock timers.
        self._write_callbacks.remove(self.nmt.on_write)
        self.add_read_callback(self._on_read)
        self.add_write_callback(self._on_write)
        self.axis_index = axis_index
        self.factory = dict(factory)
        self.increments_per_rad = increments_per_rad
        self.drive_set = None
        self.power_on()

    # --- power-up, NMT ---------------------------------------------------------------------

    def associate_network(self, network) -> None:
        super().associate_network(network)
        network.unsubscribe(0, self.nmt.on_command)

    def power_on(self, communication_only: bool = False) -> None:
        """Factory state: objects to their defaults (only 0x1000-0x1FFF for a reset
        communication), CiA 402 in SWITCH ON DISABLED, NMT pre-operational."""
        if communication_only:
            for index in [i for i in self.data_store if 0x1000 <= i < 0x2000]:
                del self.data_store[index]
        else:
            self.data_store.clear()
        for (index, sub), value in self.factory.items():
            if not communication_only or 0x1000 <= index < 0x2000:
                self.write_int(index, sub, value)
        self.nmt._state = 127
        if not communication_only:
            self.state = sm.SWITCH_ON_DISABLED
            self.controlword = 0
            self.mode = 0
            self.target = 0
            self.position = 0
            self.velocity = 0
            self.torque = 0
            self.demand_position = 0
            self.error_code = 0
            self.error_register = 0
            self.flags = 0
        self.rpdo_pending: dict[int, bytes] = {}
        self.rpdo_codecs: list[PdoCodec] = []
        self.tpdo_codecs: list[PdoCodec] = []
        self.codecs_valid = False
        self.last_sync: float | None = None
        self.syncs_without_rpdo = 0
        self.fe_since: float | None = None
        self.ramp_velocity = 0.0
        self.blocked = False
        self.next_heartbeat: float | None = None
        self._configure_from_od()

    def _configure_from_od(self) -> None:
        self.heartbeat_time = self.read_int(0x1017, 0) / 1000.0
        self.window = self.read_int(0x6065, 0)
        self.fe_timeout = self.read_int(0x6066, 0) / 1000.0
        self.limit_min = self.read_int(0x607D, 1)
        self.limit_max = self.read_int(0x607D, 2)
        self.quick_stop_option = self.read_int(0x605A, 0)
        self.quick_stop_decel = self.read_int(0x6085, 0) / self.increments_per_rad
        self.loss_periods = self.read_int(0x2010, 0)
        self.period = self.read_int(0x60C2, 1) * 10.0 ** self.read_int(0x60C2, 2)

    def nmt_command(self, command: int, timestamp: float) -> bool:
        """Apply an NMT command addressed to this node; True if a boot-up is due."""
        if command in (129, 130):
            self.power_on(communication_only=command == 130)
            return True
        if command == 1:
            self.build_codecs()
            self.nmt._state = 5
        elif command == 2:
            self.nmt._state = 4
        elif command == 128:
            self.nmt._state = 127
        return False

    @property
    def nmt_state(self) -> int:
        return self.nmt._state

    # --- object access ---------------------------------------------------------------------

    def read_int(self, index: int, sub: int) -> int:
        od = self._find_object(index, sub)
        raw = self.data_store.get(index, {}).get(sub)
        if raw is None:
            return int(od.value if od.value is not None else od.default)
        return int(od.decode_raw(raw))

    def write_int(self, index: int, sub: int, value: int) -> None:
        od = self._find_object(index, sub)
        self.data_store.setdefault(index, {})[sub] = od.encode_raw(int(value))

    def _on_read(self, index: int, subindex: int, od):
        if index in _ATTRIBUTES:
            return getattr(self, _ATTRIBUTES[index])
        if index == 0x6040:
            return self.controlword
        if index == 0x6060:
            return self.mode
        if index == 0x607A:
            return self.target
        return None

    def _on_write(self, index: int, subindex: int, od, data: bytes) -> None:
        """SDO writes (and our own PDO latching): validate, then act like a real drive."""
        value = od.decode_raw(data) if od.data_type in canopen.objectdictionary.NUMBER_TYPES else None
        if index == 0x6060:
            if value not in (0, CSP_MODE):
                raise SdoAbortedError(_ABORT_VALUE_RANGE)
            self.mode = value
        elif index == 0x6040:
            self.apply_controlword(value, self.drive_set.now() if self.drive_set else 0.0)
        elif index == 0x607A:
            self.target = value
        elif index == 0x60C2 and subindex == 1 and value == 0:
            raise SdoAbortedError(_ABORT_VALUE_RANGE)
        elif 0x1400 <= index <= 0x1BFF:
            self.codecs_valid = False
        if index in (0x1017, 0x6065, 0x6066, 0x607D, 0x605A, 0x6085, 0x2010, 0x60C2):
            self.data_store.setdefault(index, {})[subindex] = bytes(data)
            self._configure_from_od()
            if index == 0x60C2 and self.drive_set is not None:
                self.drive_set.period_changed(self.period)
            if index == 0x1017:
                self.next_heartbeat = None

    def build_codecs(self) -> None:
        """Read the PDO mapping objects into struct layouts (on NMT start or on first use)."""
        self.rpdo_codecs = [c for c in (PdoCodec.read(self, 0x1400 + n, 0x1600 + n) for n in range(2)) if c]
        self.tpdo_codecs = [c for c in (PdoCodec.read(self, 0x1800 + n, 0x1A00 + n) for n in range(2)) if c]
        self.codecs_valid = True

    # --- CiA 402 ---------------------------------------------------------------------------

    @property
    def statusword(self) -> int:
        return sm.state_bits(self.state) | sm.SW_REMOTE | self.flags

    def apply_controlword(self, controlword: int, now: float) -> None:
        previous, self.controlword = self.controlword, controlword
        new, transition = sm.next_state(self.state, controlword, previous, self.quick_stop_option)
        if transition is None:
            return
        if transition == 15:
            self.error_code = 0
            self.error_register = 0
            self.flags = 0
            self.blocked = False
            self.emcy.reset()
        if new == sm.OPERATION_ENABLED:
            self.drive_set.hold_axis(self.axis_index)
            self.fe_since = None
            self.syncs_without_rpdo = 0
        if new == sm.QUICK_STOP_ACTIVE:
            self.ramp_velocity = self.drive_set.axis_velocity(self.axis_index)
        self.state = new

    def fault(self, code: int, now: float) -> None:
        """Fault reaction: EMCY, error code and register, brake closed; the state reads FAULT
        once this SYNC's step is done."""
        if self.state in (sm.FAULT, sm.FAULT_REACTION_ACTIVE):
            return
        self.error_code = code
        self.error_register = _ERROR_REGISTER.get(code >> 12, 0x01)
        self.state = sm.FAULT_REACTION_ACTIVE
        self.emcy.send(code, self.error_register, struct.pack("<H", self.statusword))

    @property
    def powered(self) -> bool:
        return self.state in (sm.OPERATION_ENABLED, sm.QUICK_STOP_ACTIVE)

    # --- the SYNC cycle --------------------------------------------------------------------

    def on_rpdo(self, can_id: int, data: bytearray, timestamp: float) -> None:
        self.rpdo_pending[can_id] = bytes(data)
        if self.last_sync is not None and self.state == sm.OPERATION_ENABLED:
            with self.drive_set.lock:   # the realtime service thread watches too
                self.check_watchdog(timestamp)

    def latch(self, now: float) -> None:
        """At SYNC: take the RPDOs received since the last one and watch for lost SYNC/RPDO."""
        if not self.codecs_valid:
            self.build_codecs()
        enabled = self.state == sm.OPERATION_ENABLED
        if self.last_sync is not None and enabled and self.loss_periods:
            if now - self.last_sync > (self.loss_periods + 0.5) * self.period:
                self.fault(0x8700, now)
        self.last_sync = now
        if self.rpdo_pending:
            pending, self.rpdo_pending = self.rpdo_pending, {}
            for codec in self.rpdo_codecs:
                data = pending.get(codec.cob_id)
                if data is None:
                    continue
                if len(data) != codec.struct.size:
                    continue
                for (index, sub), value in zip(codec.objects, codec.struct.unpack(data)):
                    if index == 0x6040:
                        self.apply_controlword(value, now)
                    elif index == 0x607A:
                        self.target = value
                    else:
                        self.write_int(index, sub, value)
            self.syncs_without_rpdo = 0
        elif enabled and self.loss_periods:
            self.syncs_without_rpdo += 1
            if self.syncs_without_rpdo > self.loss_periods:
                self.fault(0x8250, now)

    def check_watchdog(self, now: float) -> None:
        """Between SYNCs (any frame, or the realtime service tick): has SYNC stopped?"""
        if (self.state == sm.OPERATION_ENABLED and self.loss_periods and self.last_sync is not None
                and now - self.last_sync > (self.loss_periods + 0.5) * self.period):
            self.fault(0x8700, now)

    def demand(self, q_now: float) -> float:
        """The position [rad] the axis is to reach at the end of this period."""
        if self.state == sm.OPERATION_ENABLED and self.mode == CSP_MODE:
            if self.limit_min < self.limit_max and not self.limit_min <= self.target <= self.limit_max:
                self.fault(0x8612, self.last_sync or 0.0)
                return q_now
            self.demand_position = self.target
            return self.target / self.increments_per_rad
        if self.state == sm.QUICK_STOP_ACTIVE:
            v0 = self.ramp_velocity
            dv = self.quick_stop_decel * self.period
            v1 = math.copysign(max(abs(v0) - dv, 0.0), v0)
            self.ramp_velocity = v1
            reference = self.drive_set.axis_reference(self.axis_index) + 0.5 * (v0 + v1) * self.period
            self.demand_position = round(reference * self.increments_per_rad)
            return reference
        self.demand_position = self.position
        return q_now

    def settle(self, q: float, w: float, motor_torque: float, saturated: bool, rated: float,
               now: float) -> None:
        """After the axis step: actual values, monitoring, the drive's own state changes."""
        if self.state == sm.FAULT_REACTION_ACTIVE:
            self.state = sm.FAULT
        ipr = self.increments_per_rad
        self.position = round(q * ipr)
        self.velocity = round(w * ipr)
        self.torque = max(-32768, min(32767, round(1000.0 * motor_torque / rated)))
        flags = 0
        if saturated:
            flags |= sm.SW_INTERNAL_LIMIT
        if self.state == sm.OPERATION_ENABLED:
            error = abs(self.demand_position - self.position)
            if self.mode == CSP_MODE:
                flags |= sm.SW_FOLLOWING
            if self.window != 0xFFFFFFFF and error > self.window:
                flags |= sm.SW_FOLLOWING_ERROR
                if self.fe_since is None:
                    self.fe_since = now
                if now - self.fe_since >= self.fe_timeout:
                    self.flags = flags
                    self.fault(0x8611, now)
                    return
            else:
                self.fe_since = None
        elif self.state == sm.QUICK_STOP_ACTIVE and self.ramp_velocity == 0.0:
            if abs(w) < max(self.quick_stop_decel * self.period, 1e-4):
                flags |= sm.SW_TARGET_REACHED
                if self.quick_stop_option in (1, 2):
                    self.state = sm.SWITCH_ON_DISABLED
        self.flags = flags

    @property
    def following_error(self) -> int:
        """0x60F4 [increments]."""
        return self.demand_position - self.position

    def send_tpdos(self) -> None:
        if self.nmt._state != 5:
            return
        send = self.network.send_message
        for codec in self.tpdo_codecs:
            if codec.getter is not None:
                values = codec.getter(self)
            else:
                values = [getattr(self, _ATTRIBUTES[i]) if i in _ATTRIBUTES else self.read_int(i, s)
                          for i, s in codec.objects]
            send(codec.cob_id, codec.struct.pack(*values))

    def describe_fault(self) -> str:
        return f"0x{self.error_code:04X} {emcy_meaning(self.error_code)}"
