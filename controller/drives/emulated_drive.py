"""One emulated CiA 402 servo drive: a canopen LocalNode composed of its parts.

As canopen's ``LocalNode`` composes ``sdo``, ``pdo``, ``nmt`` and ``emcy``, the drive adds

- ``power``: the CiA 402 power state machine (:mod:`controller.drives.power_state`);
- ``errors``: error code, register, history, EMCY and fault reaction (:mod:`controller.drives.drive_errors`);
- ``image``: its PDO layouts and the RPDOs pending until SYNC (:mod:`controller.drives.pdo_image`);
- ``servo``: mode, set-points, actual values, the exchange with its axis (:mod:`controller.drives.servo`);
- ``motion``: the profile generators and stop ramps (:mod:`controller.drives.cia402_modes`);
- ``watchdogs``: SYNC, RPDO and life guarding deadlines, the heartbeat (:mod:`controller.drives.drive_watchdogs`);

and itself keeps the object dictionary's access: every object of its EDS is answered over SDO
(live values such as the statusword through a read callback), and a write acts as it does on
a real drive (a controlword written by SDO walks the state machine exactly as one received in
RPDO 1). What happens at SYNC is run by the :class:`~controller.drives.drive_set.DriveSet` for
all six drives together, which calls :meth:`latch`, ``servo.demand``, then ``servo.settle`` with
the axis model's new state, then ``image.tpdo_frames``.
"""

from __future__ import annotations

import math

import canopen
from canopen.sdo import SdoAbortedError

from controller.drives.cia402_modes import SUPPORTED_MODES, Motion, option_allowed
from controller.drives.drive_errors import ABORT_VALUE_RANGE, DriveErrors
from controller.drives.drive_nmt import ABORT_NO_OBJECT, ABORT_NO_SUB, NetworkManagement
from controller.drives.drive_watchdogs import Watchdogs
from controller.drives.homing import METHODS as HOMING_METHODS
from controller.drives.pdo_codec import GETTERS
from controller.drives.pdo_config import check_write as check_pdo_write
from controller.drives.pdo_config import is_pdo_object
from controller.drives.pdo_image import PdoImage
from controller.drives.power_state import PowerStateMachine
from controller.drives.servo import Servo
from controller.drives.storage import ParameterStore
from controller.drives.switches import Switches
from controller.fieldbus import cia402 as sm

STOPPED = 4
ABORT_TOO_HIGH = 0x06090031
ABORT_TOO_LOW = 0x06090032
# objects whose value the drive keeps in attributes: re-read on every write
#: The slowest quick-stop deceleration 0x6085 a drive accepts, as a share of its factory value (the
#: axis's own): a stop from full speed takes at most ten times as long as with the factory ramp.
MIN_QUICK_STOP_SHARE = 0.1
_CONFIG_OBJECTS = (0x1017, 0x6065, 0x6066, 0x607D, 0x605A, 0x6085, 0x2010, 0x60C2, 0x2011)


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
        self._nmt_code = 0             # NMT state (see nmt_state)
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
        # the configuration the drive keeps in attributes (from _CONFIG_OBJECTS, see _configure_from_od)
        self.heartbeat_time = 0.0              # 0x1017 [s]
        self.window = 0                        # 0x6065 following error window [increments]
        self.fe_timeout = 0.0                  # 0x6066 [s]
        self.limit_min = self.limit_max = 0    # 0x607D software position limits [increments]
        self.quick_stop_option = 0             # 0x605A
        self.quick_stop_decel_inc = 0          # 0x6085 [increments/s^2]
        self.homing_required = False           # 0x2011: an incremental encoder
        self.loss_periods = 0                  # 0x2010 SYNC/RPDO loss periods
        self.period = 0.004                    # 0x60C2 interpolation period [s]
        # the parts
        self.power = PowerStateMachine(self)
        self.errors = DriveErrors(self)
        self.image = PdoImage(self)
        self.servo = Servo(self)
        self.motion = Motion(self)
        self.watchdogs = Watchdogs(self)
        self.power_on()

    # --- power-up --------------------------------------------------------------------------

    def associate_network(self, network) -> None:
        super().associate_network(network)
        network.unsubscribe(0, self.nmt.on_command)
        # SDO requests pass the drive first: none is served in STOPPED (CiA 301)
        network.unsubscribe(self.sdo.rx_cobid, self.sdo.on_request)
        network.subscribe(self.sdo.rx_cobid, self._on_sdo_request)
        self.watchdogs.consume_heartbeat(0, 0)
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
        self.watchdogs.reset_guarding()
        self._set_nmt(127)
        if not communication_only:
            self.power.reset()
            self.servo.reset()
            self.errors.reset()
            self.motion.clear()
            self.motion.end_stop()
        self.image.reset()
        self.watchdogs.reset()
        self.servo.fe_since = None
        self.servo.blocked = False
        self.servo.set_torque(None)
        self._configure_from_od()
        self.watchdogs.consume_heartbeat(0, 0)
        if not communication_only:
            self.servo.encoder_power_up()

    def attach(self, drive_set) -> None:
        """Join the drive set that runs this drive's axis model (then the encoder powers up)."""
        self.drive_set = drive_set
        self.servo.encoder_power_up()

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

    # --- what others read ------------------------------------------------------------------

    @property
    def state(self) -> str:
        """The CiA 402 state."""
        return self.power.state

    @property
    def statusword(self) -> int:
        return self.power.statusword

    @property
    def powered(self) -> bool:
        return self.power.powered

    @property
    def error_code(self) -> int:
        """0x603F: the last fault's code (0 after a fault reset)."""
        return self.errors.code

    @property
    def position_valid(self) -> bool:
        return self.servo.homed

    @property
    def digital_inputs(self) -> int:
        """0x60FD: the joint's limit and home switches at its actual position."""
        if self.drive_set is None:
            return 0
        return self.switches.inputs(self.drive_set.axis_position(self.axis_index))

    def fault(self, code: int, now: float) -> None:
        """A fault found outside the drive's own monitoring (an injected one, a slipping brake)."""
        self.errors.fault(code, now)

    def describe_fault(self) -> str:
        return self.errors.describe()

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

    def _check_subindex(self, index: int, subindex: int) -> None:
        """CiA 301: a VAR has only sub-index 0; an array or record only the sub-indices it
        declares (canopen would make up any sub-index of an array from its first entry)."""
        entry = self.object_dictionary[index]
        if isinstance(entry, canopen.objectdictionary.ODVariable):
            if subindex != 0:
                raise SdoAbortedError(ABORT_NO_SUB)
        elif subindex not in entry.subindices:
            raise SdoAbortedError(ABORT_NO_SUB)

    def _on_read(self, index: int, subindex: int, od):
        self._check_subindex(index, subindex)
        getter = GETTERS.get(index)
        if getter is not None:
            return getter(self)
        if index in (0x1010, 0x1011) and subindex:
            return 1                           # stores on command / restores the defaults
        if index == 0x1003:                    # pre-defined error field, newest first
            return self.errors.read_history(subindex)
        if index == 0x6040:
            return self.power.controlword
        if index == 0x6060:
            return self.servo.mode
        if index == 0x607A:
            return self.servo.target
        return None

    def _on_write(self, index: int, subindex: int, od, data: bytes) -> None:
        """SDO writes (and our own PDO latching): validate, then act like a real drive."""
        self._check_subindex(index, subindex)
        value = od.decode_raw(data) if od.data_type in canopen.objectdictionary.NUMBER_TYPES else None
        if index == 0x6060:
            if value not in (0,) + SUPPORTED_MODES:
                raise SdoAbortedError(ABORT_VALUE_RANGE)
            self.servo.set_mode(value)
        elif index == 0x6098 and value not in (0,) + HOMING_METHODS:
            raise SdoAbortedError(ABORT_VALUE_RANGE)
        elif index == 0x6086 and value != 0:
            raise SdoAbortedError(ABORT_VALUE_RANGE)
        elif index == 0x6085 and value < MIN_QUICK_STOP_SHARE * self.factory.get((0x6085, 0), 0):
            raise SdoAbortedError(ABORT_TOO_LOW)   # a quick stop that cannot stop (issue 25)
        elif index in (0x605A, 0x605B, 0x605C, 0x605D, 0x605E) and not option_allowed(index, value):
            raise SdoAbortedError(ABORT_VALUE_RANGE)
        elif index in (0x1010, 0x1011):
            self.parameter_command(index, subindex, value)
        elif index == 0x1003:
            self.errors.write_history(subindex, value)
        elif index == 0x6040:
            self.power.apply_controlword(value, self.drive_set.now() if self.drive_set else 0.0)
        elif index == 0x607A:
            self.servo.target = value
        elif index == 0x60C2 and subindex == 1 and value == 0:
            raise SdoAbortedError(ABORT_VALUE_RANGE)
        elif is_pdo_object(index):
            check_pdo_write(self, index, subindex, value)
            self.image.invalidate()
        elif index == 0x1014:
            if value & 0x3FFFF800:                 # (no extended frames)
                raise SdoAbortedError(ABORT_VALUE_RANGE)
            self.emcy.cob_id = value & 0x7FF
        elif index == 0x1016:
            self.watchdogs.consume_heartbeat(subindex, value)
        if value is not None:                      # the EDS's LowLimit / HighLimit
            if od.min is not None and value < od.min:
                raise SdoAbortedError(ABORT_TOO_LOW)
            if od.max is not None and value > od.max:
                raise SdoAbortedError(ABORT_TOO_HIGH)
        if index in _CONFIG_OBJECTS:
            self.data_store.setdefault(index, {})[subindex] = bytes(data)
            self._configure_from_od()
            if index == 0x60C2 and self.drive_set is not None:
                self.drive_set.period_changed(self.period)
            if index == 0x1017:
                self.watchdogs.next_heartbeat = None
            if index == 0x2011:                    # another encoder: it powers up anew
                self.servo.encoder_power_up()

    # --- the SYNC cycle --------------------------------------------------------------------

    def _on_sdo_request(self, can_id: int, data: bytearray, timestamp: float) -> None:
        if self.nmt_state == STOPPED:
            return
        if self.drive_set is None:
            self.sdo.on_request(can_id, data, timestamp)
            return
        with self.drive_set.lock:   # (the realtime service thread steps the drives too)
            self.drive_set.frame_arrived(timestamp)
            self.sdo.on_request(can_id, data, timestamp)
            self.drive_set.cycle.send_events(timestamp)

    def on_rpdo(self, can_id: int, data: bytearray, timestamp: float) -> None:
        drive_set = self.drive_set
        with drive_set.lock:        # the realtime service thread steps the drives too
            if not drive_set.co_simulated or drive_set.cycle.event_nodes:
                drive_set.frame_arrived(timestamp)
            image = self.image
            image.receive(can_id, data, timestamp)
            if self.watchdogs.last_sync is not None and self.power.state == sm.OPERATION_ENABLED:
                self.watchdogs.check(timestamp)
            if image.event_tpdos and image.received:
                drive_set.cycle.send_events(timestamp)

    def latch(self, now: float) -> None:
        """At SYNC: take the RPDOs received since the last one and watch for lost SYNC/RPDO."""
        image = self.image
        if not image.valid:
            image.build()
        enabled = self.power.state == sm.OPERATION_ENABLED
        watchdogs = self.watchdogs
        watchdogs.on_sync(now)
        if image.apply_pending(now):
            watchdogs.syncs_without_rpdo = 0
        else:
            watchdogs.on_rpdos(False, enabled, now)
        self.servo.on_sync(now)
