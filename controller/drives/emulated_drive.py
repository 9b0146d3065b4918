"""One emulated CiA 402 servo drive: a canopen LocalNode with its power state machine and modes.

The drive answers every object of its EDS over SDO (live values such as the statusword are read
through a read callback), and a controlword written by SDO walks the state machine exactly as
one received in RPDO 1 does. What happens at SYNC (latch RPDOs, step the axis, send TPDOs) is
run by the :class:`~controller.drives.drive_set.DriveSet` for all six drives together, which calls the
methods below in order: :meth:`latch`, :meth:`demand`, then :meth:`settle` with the axis model's
new state, then :meth:`tpdo_frames` (the drive set sends all drives' TPDOs at once). Cyclic
synchronous position (0x6060 = 8) takes a fast path; the other modes and every stop ramp are run
by :class:`~controller.drives.cia402_modes.Motion`.
"""

from __future__ import annotations

import math
import struct

import canopen
from canopen.sdo import SdoAbortedError

from controller.fieldbus import EDS_PATH
from controller.fieldbus import cia402 as sm
from controller.drives.drive_nmt import ABORT_NO_OBJECT, ABORT_NO_SUB, NetworkManagement
from controller.fieldbus.emcy import emcy_meaning
from controller.drives.homing import METHODS as HOMING_METHODS
from controller.drives.cia402_modes import CSP, CST, CSV, PV, SUPPORTED_MODES, Motion, option_allowed
from controller.drives.pdo_codec import ATTRIBUTES as _ATTRIBUTES
from controller.drives.pdo_codec import PdoCodec
from controller.drives.storage import ParameterStore
from controller.drives.switches import Switches

CSP_MODE = CSP

_ABORT_VALUE_RANGE = 0x06090030
_CYCLIC = (CSP, CSV, CST)
ERROR_HISTORY = 8   # sub-indices of 0x1003
# The cyclic modes need a set-point every SYNC: only they watch for lost SYNCs and RPDOs (0x2010).
# objects whose value the drive keeps in attributes: re-read on every write
_CONFIG_OBJECTS = (0x1017, 0x6065, 0x6066, 0x607D, 0x605A, 0x6085, 0x2010, 0x60C2, 0x2011)
# the SYNC path's constants as module globals (one lookup each)
_ENABLED, _FAULT_REACTION = sm.OPERATION_ENABLED, sm.FAULT_REACTION_ACTIVE
_SW_INTERNAL_LIMIT, _SW_FOLLOWING, _SW_FOLLOWING_ERROR = sm.SW_INTERNAL_LIMIT, sm.SW_FOLLOWING, sm.SW_FOLLOWING_ERROR
_ERROR_REGISTER = {0x2: 0x03, 0x7: 0x81, 0x8: 0x11}  # by the code's first hex digit: generic + class bit


class EmulatedDrive(NetworkManagement, canopen.LocalNode):
    """A CiA 402 servo drive: profile position, profile velocity, homing, cyclic synchronous
    position, velocity and torque (0x6502), the stop option codes, NMT with heartbeat or node
    guarding, and stored parameters.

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
    switches : Switches
        The joint's home and limit switches (0x60FD, homing).
    travel : (float, float)
        The joint's mechanical travel [rad]; a homing search beyond it is a homing error.
    rated_torque, gear_ratio : float
        Motor rated torque [N m] (0x6071/0x6077 = 1000) and motor turns per joint turn.
    torque_limit_decel : float
        Deceleration [increments/s^2] at peak torque (the "current limit" stop ramps).
    parameter_dir : path or None
        Folder of the stored parameters (0x1010/0x1011; :mod:`controller.drives.storage`).
    """

    def __init__(self, node_id: int, axis_index: int, object_dictionary, factory: dict,
                 increments_per_rad: float, *, switches: Switches | None = None,
                 travel: tuple[float, float] = (-math.inf, math.inf), rated_torque: float = 1.0,
                 gear_ratio: float = 1.0, torque_limit_decel: float = 1e9,
                 parameter_dir=None):
        super().__init__(node_id, object_dictionary)
        self._variables: dict = {}     # (index, sub) -> the object dictionary's entry
        self.add_read_callback(self._on_read)
        self.add_write_callback(self._on_write)
        self.axis_index = axis_index
        self.factory = dict(factory)
        self.increments_per_rad = increments_per_rad
        self.switches = switches or Switches()
        self.travel = travel
        self.rated_torque, self.gear_ratio = rated_torque, gear_ratio
        self.torque_limit_decel = torque_limit_decel
        self.drive_set = None
        self.parameters = ParameterStore(parameter_dir, node_id)
        self.observer = None                   # callable (node, what, old, new) on NMT/CiA 402 changes
        self.state = sm.SWITCH_ON_DISABLED
        self.rpdo_ids = {0x200 + node_id}      # the drive set subscribes RPDO 1's default COB-ID
        self.motion = Motion(self)
        self.power_on()

    # --- power-up, NMT ---------------------------------------------------------------------

    def associate_network(self, network) -> None:
        super().associate_network(network)
        network.unsubscribe(0, self.nmt.on_command)
        handlers = getattr(network, "remote_handlers", None)
        if handlers is not None:
            handlers[0x700 + self.id] = self.on_guard_request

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
        self._load_stored(communication_only)
        self.guard_toggle = 0
        self.last_guard: float | None = None
        self._set_nmt(127)
        if not communication_only:
            self._set_state(sm.SWITCH_ON_DISABLED)
            self.controlword = 0
            self.mode = 0
            self.target = 0
            self.position = 0
            self.velocity = 0
            self.torque = 0
            self.demand_position = 0
            self.error_code = 0
            self.error_register = 0
            self.error_history: list[int] = []
            self.flags = 0
            self.brake_status = 0              # sm.SW_BRAKE_OPEN while the holding brake is released
            self.homed = False
            self.offset = 0
            self.motion.clear()
            self.motion.end_stop()
        self.rpdo_pending: dict[int, bytes] = {}
        self.rpdo_codecs: list[PdoCodec] = []
        self.tpdo_codecs: list[PdoCodec] = []
        self.codecs_valid = False
        self.last_sync: float | None = None
        self.syncs_without_rpdo = 0
        self.sync_clock = 0.0                  # periods since power-up x period [s]: profile timers
        self.fe_since: float | None = None
        self.blocked = False
        self.next_heartbeat: float | None = None
        self._torque(None)
        self._configure_from_od()
        if not communication_only:
            self._encoder_power_up()

    def attach(self, drive_set) -> None:
        """Join the drive set that runs this drive's axis model (then the encoder powers up)."""
        self.drive_set = drive_set
        self._encoder_power_up()

    def _encoder_power_up(self) -> None:
        """An absolute encoder knows where it is (homed, 0x6064 = joint angle x increments);
        an incremental one (0x2011 = 1, homing required) counts from 0 where it powered up and
        gives no valid position until homed."""
        self.homed = not self.homing_required
        self.offset = 0
        if self.homing_required and self.drive_set is not None:
            q = self.drive_set.axis_position(self.axis_index)
            self.offset = -round(q * self.increments_per_rad)
            self.position = 0

    def set_position_offset(self, offset: int) -> None:
        """Homing done: 0x6064 = joint angle x increments + ``offset`` from now on."""
        self.position += offset - self.offset
        self.demand_position += offset - self.offset
        self.target += offset - self.offset
        self.offset = offset
        self.homed = True

    @property
    def position_valid(self) -> bool:
        return self.homed

    @property
    def digital_inputs(self) -> int:
        """0x60FD: the joint's limit and home switches at its actual position."""
        if self.drive_set is None:
            return 0
        return self.switches.inputs(self.drive_set.axis_position(self.axis_index))

    def _configure_from_od(self) -> None:
        self.heartbeat_time = self.read_int(0x1017, 0) / 1000.0
        self.window = self.read_int(0x6065, 0)
        self.fe_timeout = self.read_int(0x6066, 0) / 1000.0
        self.limit_min = self.read_int(0x607D, 1)
        self.limit_max = self.read_int(0x607D, 2)
        self.quick_stop_option = self.read_int(0x605A, 0)
        self.quick_stop_decel_inc = self.read_int(0x6085, 0)
        self.homing_required = bool(self.read_int(0x2011, 0))
        self.loss_periods = self.read_int(0x2010, 0)
        self.period = self.read_int(0x60C2, 1) * 10.0 ** self.read_int(0x60C2, 2)

    def _set_state(self, new: str) -> None:
        """Change the CiA 402 state (a plain attribute for the SYNC path; changes go through
        here so that an observer hears of each)."""
        old, self.state = self.state, new
        if old != new and self.observer is not None:
            self.observer(self, "state", old, new)

    # --- object access ---------------------------------------------------------------------

    def add_write_callback(self, callback) -> None:
        """canopen's LocalNode registers its NMT slave here, whose writes to 0x1017 would start
        a wall-clock heartbeat timer; the drive set runs NMT and the heartbeats on bus time
        instead, so that one callback is not taken."""
        if getattr(callback, "__func__", None) is canopen.nmt.NmtSlave.on_write:
            return
        super().add_write_callback(callback)

    def variable(self, index: int, sub: int):
        """The object dictionary's entry of ``index``/``sub`` (an SdoAbortedError where there is
        none), looked up once: RPDOs write some every cycle."""
        key = (index, sub)
        od = self._variables.get(key)
        if od is None:
            if index not in self.object_dictionary:
                raise SdoAbortedError(ABORT_NO_OBJECT)
            od = self.object_dictionary[index]
            if not isinstance(od, canopen.objectdictionary.ODVariable):   # a record or an array
                if sub not in od:
                    raise SdoAbortedError(ABORT_NO_SUB)
                od = od[sub]
            self._variables[key] = od
        return od

    def read_int(self, index: int, sub: int) -> int:
        od = self.variable(index, sub)
        raw = self.data_store.get(index, {}).get(sub)
        if raw is None:
            return int(od.value if od.value is not None else od.default)
        return int(od.decode_raw(raw))

    def write_int(self, index: int, sub: int, value: int) -> None:
        od = self.variable(index, sub)
        self.data_store.setdefault(index, {})[sub] = od.encode_raw(int(value))

    def _on_read(self, index: int, subindex: int, od):
        if index in _ATTRIBUTES:
            return getattr(self, _ATTRIBUTES[index])
        if index in (0x1010, 0x1011) and subindex:
            return 1                           # stores on command / restores the defaults
        if index == 0x1003:                    # pre-defined error field, newest first
            if subindex == 0:
                return len(self.error_history)
            return self.error_history[subindex - 1] if subindex <= len(self.error_history) else 0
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
            if value not in (0,) + SUPPORTED_MODES:
                raise SdoAbortedError(_ABORT_VALUE_RANGE)
            self.set_mode(value)
        elif index == 0x6098 and value not in (0,) + HOMING_METHODS:
            raise SdoAbortedError(_ABORT_VALUE_RANGE)
        elif index == 0x6086 and value != 0:
            raise SdoAbortedError(_ABORT_VALUE_RANGE)
        elif index in (0x605A, 0x605B, 0x605C, 0x605D, 0x605E) and not option_allowed(index, value):
            raise SdoAbortedError(_ABORT_VALUE_RANGE)
        elif index in (0x1010, 0x1011):
            self.parameter_command(index, subindex, value)
        elif index == 0x1003:
            if subindex != 0 or value != 0:    # CiA 301: only 0 may be written, to sub 0: clear
                raise SdoAbortedError(_ABORT_VALUE_RANGE)
            self.error_history = []
        elif index == 0x6040:
            self.apply_controlword(value, self.drive_set.now() if self.drive_set else 0.0)
        elif index == 0x607A:
            self.target = value
        elif index == 0x60C2 and subindex == 1 and value == 0:
            raise SdoAbortedError(_ABORT_VALUE_RANGE)
        elif 0x1400 <= index <= 0x1BFF:
            self.codecs_valid = False
        if index in _CONFIG_OBJECTS:
            self.data_store.setdefault(index, {})[subindex] = bytes(data)
            self._configure_from_od()
            if index == 0x60C2 and self.drive_set is not None:
                self.drive_set.period_changed(self.period)
            if index == 0x1017:
                self.next_heartbeat = None
            if index == 0x2011:                    # another encoder: it powers up anew
                self._encoder_power_up()

    def build_codecs(self) -> None:
        """Read the PDO mapping objects into struct layouts (on NMT start or on first use)."""
        self.rpdo_codecs = [c for c in (PdoCodec.read(self, 0x1400 + n, 0x1600 + n) for n in range(4)) if c]
        self.tpdo_codecs = [c for c in (PdoCodec.read(self, 0x1800 + n, 0x1A00 + n) for n in range(4)) if c]
        self.codecs_valid = True
        if self.network is not None:           # receive RPDOs on whatever COB-IDs they were given
            for codec in self.rpdo_codecs:
                if codec.cob_id not in self.rpdo_ids:
                    self.rpdo_ids.add(codec.cob_id)
                    self.network.subscribe(codec.cob_id, self.on_rpdo)

    # --- CiA 402 ---------------------------------------------------------------------------

    @property
    def statusword(self) -> int:
        return sm.state_bits(self.state) | sm.SW_REMOTE | self.flags | self.brake_status

    def set_mode(self, mode: int) -> None:
        """0x6060: switch the mode of operation (also while enabled: the new mode's generator
        starts from the present reference, so the axis does not jump)."""
        if mode == self.mode:
            return
        self.mode = mode
        self.motion.clear()
        if self.drive_set is not None:
            self.motion.take_reference()
            if mode == CSP:
                self.target = round(self.motion.p)

    def apply_controlword(self, controlword: int, now: float) -> None:
        previous, self.controlword = self.controlword, controlword
        new, transition = sm.next_state(self.state, controlword, previous, self.quick_stop_option)
        if transition is None:
            if self.mode != CSP:
                self.motion.on_controlword(controlword, previous)
            return
        if transition == 15:
            self.error_code = 0
            self.error_register = 0
            self.flags = 0
            self.blocked = False
            self.emcy.reset()
        motion = self.motion
        if new == sm.OPERATION_ENABLED:
            if self.state != sm.QUICK_STOP_ACTIVE:
                self.drive_set.hold_axis(self.axis_index)
            motion.end_stop()
            motion.clear()
            motion.take_reference()
            if self.mode == CSP:
                self.target = round(motion.p)
            self.fe_since = None
            self.syncs_without_rpdo = 0
        elif self.state == sm.OPERATION_ENABLED and transition in (5, 8, 11):
            option = {5: self.read_int(0x605C, 0), 8: self.read_int(0x605B, 0),
                      11: self.quick_stop_option}[transition]
            ramp = motion.ramp_of(option) if transition == 11 or option == 1 else None
            if ramp is None:                       # option 0: disable the drive function now
                new = sm.SWITCH_ON_DISABLED if transition == 11 else new
            elif transition == 11:
                motion.begin_stop(ramp, sm.SWITCH_ON_DISABLED if option <= 4 else None)
            else:                                  # stay enabled while the slow-down ramp runs
                motion.begin_stop(ramp, new)
                return
        else:
            motion.end_stop()
        self._set_state(new)
        motion.on_controlword(controlword, previous)

    def fault(self, code: int, now: float) -> None:
        """Fault reaction (0x605E): EMCY, error code and register; option 0 closes the brake at
        once, 1-4 brake on a ramp first. The state reads FAULT once the axis stands."""
        if self.state in (sm.FAULT, sm.FAULT_REACTION_ACTIVE):
            return
        self.error_code = code
        self.error_register = _ERROR_REGISTER.get(code >> 12, 0x01)
        self.error_history = [code] + self.error_history[:ERROR_HISTORY - 1]
        powered = self.powered
        self._set_state(sm.FAULT_REACTION_ACTIVE)
        option = self.read_int(0x605E, 0)
        ramp = self.motion.ramp_of(option) if option else None
        if powered and ramp is not None and code not in (0x7305,):   # no ramp without an encoder
            self.motion.begin_stop(ramp, sm.FAULT)
        else:
            self.motion.end_stop()
        self.emcy.send(code, self.error_register, struct.pack("<H", self.statusword))

    @property
    def powered(self) -> bool:
        state = self.state
        return (state == _ENABLED or state == sm.QUICK_STOP_ACTIVE
                or (state == _FAULT_REACTION and self.motion.stop_decel is not None))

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
        sync_due = self._sync_deadline()
        if sync_due is not None and now > sync_due:
            self.fault(0x8700, now)
        self.last_sync = now
        self.sync_clock += self.period
        if self.rpdo_pending:
            pending, self.rpdo_pending = self.rpdo_pending, {}
            for codec in self.rpdo_codecs:
                data = pending.get(codec.cob_id)
                if data is None:
                    continue
                if len(data) != codec.struct.size:
                    continue
                for (index, sub), value, (start, end) in zip(codec.objects, codec.struct.unpack(data), codec.spans):
                    if index == 0x6040:
                        self.apply_controlword(value, now)
                    elif index == 0x607A:
                        self.target = value
                    elif index == 0x6060:
                        if value in SUPPORTED_MODES:
                            self.set_mode(value)
                    else:   # the raw value as write_int would encode it (same width and sign)
                        self.data_store.setdefault(index, {})[sub] = data[start:end]
            self.syncs_without_rpdo = 0
        elif enabled and self.loss_periods and self.rpdo_codecs and self.mode in _CYCLIC:
            self.syncs_without_rpdo += 1
            if self.syncs_without_rpdo > self.loss_periods:
                self.fault(0x8250, now)

    def _sync_deadline(self) -> float | None:
        """Enabled in a cyclic mode: the time by which the next SYNC must come (the SYNC-loss
        window 0x2010 after the last one), else None."""
        if (self.state == sm.OPERATION_ENABLED and self.loss_periods and self.last_sync is not None
                and self.mode in _CYCLIC):
            return self.last_sync + (self.loss_periods + 0.5) * self.period
        return None

    def _guard_deadline(self) -> float | None:
        """Guarded: the time by which the master's next guarding request must come (the life
        time 0x100C x 0x100D after the last one), else None."""
        if self.last_guard is None:
            return None
        life = self.read_int(0x100C, 0) * self.read_int(0x100D, 0) / 1000.0
        return self.last_guard + life if life > 0 else None

    def watchdog_due(self) -> float | None:
        """When :meth:`check_watchdog` next has something to find if nothing arrives before
        (the life guarding's end, the SYNC-loss window's end) or the next heartbeat is due;
        None if none of them is pending."""
        due = [d for d in (self._guard_deadline(), self._sync_deadline()) if d is not None]
        if self.heartbeat_time > 0 and self.next_heartbeat is not None:
            due.append(self.next_heartbeat)
        return min(due) if due else None

    def check_watchdog(self, now: float) -> None:
        """Between SYNCs (any frame, or the realtime service tick): has SYNC stopped? Has the
        guarding master gone quiet for the life time 0x100C x 0x100D (EMCY 0x8130)?"""
        guard_due = self._guard_deadline()
        if guard_due is not None and now > guard_due:
            self.last_guard = None
            self.life_guard_lost(now)
        sync_due = self._sync_deadline()
        if sync_due is not None and now > sync_due:
            self.fault(0x8700, now)

    def demand(self, q_now: float) -> float:
        """The position [rad] the axis is to reach at the end of this period (and, in torque
        mode, :attr:`torque_demand` [N m at the joint])."""
        motion = self.motion
        if self.state == _ENABLED and self.mode == CSP and motion.stop_decel is None:
            if not self.homed:                       # no valid position: hold
                self.demand_position = self.position
                return q_now
            if self.limit_min < self.limit_max and not self.limit_min <= self.target <= self.limit_max:
                self.fault(0x8612, self.last_sync or 0.0)
                return q_now
            self.demand_position = self.target
            return (self.target - self.offset) / self.increments_per_rad
        if not self.powered:
            self._torque(None)
            self.demand_position = self.position
            return q_now
        if self.mode == CST and motion.stop_decel is None and self.state == sm.OPERATION_ENABLED:
            self._torque(motion.torque_demand())
            self.demand_position = self.position
            return q_now
        if self.torque_demand is not None:           # leaving torque mode: brake from here
            self._torque(None)
            motion.take_reference()
        if self.state == sm.OPERATION_ENABLED and self.mode in (0, CSP) and motion.stop_decel is None:
            self.demand_position = self.position
            return q_now
        reference = motion.demand(self.last_sync or 0.0)
        self.demand_position = round(reference)
        return (reference - self.offset) / self.increments_per_rad

    def _torque(self, torque: float | None) -> None:
        """Torque control on (joint N m) or off; the drive set steps torque axes only while any is."""
        self.torque_demand = torque
        if self.drive_set is not None:
            (self.drive_set.torque_axes.discard if torque is None else self.drive_set.torque_axes.add)(
                self.axis_index)

    def settle(self, q: float, w: float, motor_torque: float, saturated: bool, rated: float,
               now: float) -> None:
        """After the axis step: actual values, monitoring, the drive's own state changes."""
        ipr = self.increments_per_rad
        self.position = round(q * ipr) + self.offset
        self.velocity = round(w * ipr)
        self.torque = max(-32768, min(32767, round(1000.0 * motor_torque / rated)))
        flags = _SW_INTERNAL_LIMIT if saturated else 0
        motion = self.motion
        if motion.stop_decel is not None:
            if motion.v == 0.0 and abs(w) < max(motion.stop_decel * self.period / ipr, 1e-4):
                flags |= sm.SW_TARGET_REACHED
                then = motion.stop_then
                if then is not None:
                    motion.end_stop()
                    self._set_state(then)
        elif self.state == _FAULT_REACTION:
            self._set_state(sm.FAULT)
        if self.state == _ENABLED:
            error = abs(self.demand_position - self.position)
            if self.mode == CSP:
                if self.homed:
                    flags |= _SW_FOLLOWING
            else:
                flags |= motion.status_bits(self.sync_clock)
                if (self.homed and self.mode in (PV, CSV, CST) and self.limit_min < self.limit_max
                        and not self.limit_min <= self.position <= self.limit_max):
                    self.flags = flags
                    self.fault(0x8612, now)
                    return
                if self.mode == CST:
                    error = 0
            if self.window != 0xFFFFFFFF and error > self.window:
                flags |= _SW_FOLLOWING_ERROR
                if self.fe_since is None:
                    self.fe_since = now
                if now - self.fe_since >= self.fe_timeout:
                    self.flags = flags
                    self.fault(0x8611, now)
                    return
            else:
                self.fe_since = None
        self.flags = flags

    @property
    def current(self) -> int:
        """0x6078 [per mille of the rated current]: the motor is modelled linear (a torque
        constant), so it reads as 0x6077."""
        return self.torque

    @property
    def following_error(self) -> int:
        """0x60F4 [increments]."""
        return self.demand_position - self.position

    def tpdo_frames(self, out: list) -> None:
        """Append this SYNC's TPDOs as ``(cob_id, data)`` to ``out`` (none unless OPERATIONAL)."""
        if self.nmt_state != 5:
            return
        for codec in self.tpdo_codecs:
            if codec.getter is not None:
                values = codec.getter(self)
            else:
                values = [getattr(self, _ATTRIBUTES[i]) if i in _ATTRIBUTES else self.read_int(i, s)
                          for i, s in codec.objects]
            out.append((codec.cob_id, codec.struct.pack(*values)))

    def describe_fault(self) -> str:
        return f"0x{self.error_code:04X} {emcy_meaning(self.error_code)}"
