"""The cabinet's CANopen master: boot, configure and enable six CiA 402 drives, then cycle.

Each :meth:`CanopenMaster.cycle` sends RPDO 1 (controlword, target position, torque offset) to
every drive, then SYNC, and collects TPDO 1/2 (statusword, position, velocity, torque, current)
into a :class:`~controller.bus.feedback.Feedback`. EMCY frames become :class:`Alarm` s; the heartbeat
consumer raises 0x8130 when a drive goes quiet. See ``controller/bus/API.md``.

The master knows a bus, a clock and, where the other end of the bus is simulated, the
:class:`~controller.fieldbus.simulation.BusSimulation` the cell root hands it (``simulation=``): it
never sees what the simulated nodes are.

Threads: during boot and SDO configuration the canopen Network receives in python-can's
Notifier thread (SDO answers, boot-ups). Once configured, the cycling thread receives itself
(TPDO decoding, EMCY, heartbeats) and steps the simulated nodes' reception too (co-simulation:
their frames, handled in order as they arrive on their bus). In lockstep a cycle is done when
the simulation's frame counters balance: no thread hand-over, no wall-clock time, so a run's
frames and simulated timestamps are the same every time. The simulated nodes get their own
receive thread back for SDO sessions and after shutdown.

Its parts live beside it: boot, SDO configuration, shutdown and the lockstep wait in
:mod:`~controller.bus.commissioning`, what it shows between cycles in
:mod:`~controller.bus.observation`, the SI/drive-unit conversions of setpoints and feedback in
:mod:`~controller.bus.drive_units`, the stop ramp in :mod:`~controller.bus.stop_ramp`, the watch
over other nodes' writes in :mod:`~controller.bus.supervision`.
"""

from __future__ import annotations

import math
import queue
import time

import canopen
import numpy as np

from controller.fieldbus.eds import object_dictionary
from controller.fieldbus import cia402 as sm
from controller.bus.alarm_book import AlarmBook
from controller.fieldbus.busload import predict_load, warn_if_overloaded
from controller.bus.clock import LockstepClock, RealtimeClock
from controller.bus.commissioning import Commissioning
from controller.bus.config import RPDO1, RPDO_BYTES, TPDO_BYTES, AxisConfig
from controller.bus.drive_units import DriveUnits
from controller.fieldbus.faults import FaultInjector
from controller.bus.feedback import Alarm, BusStatistics, Feedback, emcy_meaning
from controller.bus.image import ProcessImage
from controller.bus.observation import MasterObservation
from controller.bus.nmt_watch import NmtWatch
from controller.bus.stop_ramp import StopRamp
from controller.fieldbus.emcy import STOP_NOT_SLOWING
from controller.fieldbus.logs import BusLog
from controller.fieldbus.network import CellNetwork, open_bus
from controller.fieldbus.simulation import BusSimulation
from controller.bus.supervision import DriveSupervision
from controller.fieldbus.scaling import INT32_MAX, scalings_of
from controller.errors import BusConfigError, DriveStateError


def _never() -> bool:
    return False

_ENABLED = sm.OPERATION_ENABLED
#: The states a master steers towards (:func:`~controller.fieldbus.cia402.controlword_towards`)
_STEERABLE = (sm.OPERATION_ENABLED, sm.SWITCHED_ON, sm.READY_TO_SWITCH_ON, sm.SWITCH_ON_DISABLED)
#: controlword_towards(state, wanted) for every state a statusword can report (what
#: _controlword gives while no fault reset is under way and no quick stop is wanted)
_TOWARDS = {(state, wanted): sm.controlword_towards(state, wanted)
            for state in sm.STATES for wanted in _STEERABLE}

#: [deg/s] an axis slower than this stands (the end of a stop, see stop_ramp)
STANDSTILL_DEG_S = 1.0


class CanopenMaster(MasterObservation, Commissioning):
    """The master of one CAN channel (nodes 1..6 by default). Options: see ``API.md``."""

    def __init__(self, robot, interface: str = "virtual", channel="cell", *, clock: str = "lockstep",
                 period: float = 0.004, bitrate: int = 1_000_000, node_ids=(1, 2, 3, 4, 5, 6),
                 heartbeat_period: float = 0.05, heartbeat_timeout: float | None = None,
                 following_error_window=None, following_error_timeout: float = 0.02,
                 sync_timeout_periods: int = 3, quick_stop_deceleration=None,
                 software_limits: bool = True, log=None, faults: FaultInjector | None = None,
                 sdo_timeout: float = 0.5, late_tolerance: float = 0.001,
                 simulation: BusSimulation | None = None, restore_factory: bool = False):
        if clock not in ("lockstep", "realtime"):
            raise BusConfigError(f"clock must be 'lockstep' or 'realtime', got {clock!r}")
        if not 0.001 - 1e-12 <= period <= 0.016 + 1e-12 or abs(period * 1000 - round(period * 1000)) > 1e-9:
            raise BusConfigError(f"period must be a whole number of ms from 1 to 16 ms, got {period * 1e3:g} ms")
        self.robot = robot
        self.n = len(robot.joints)
        self.node_ids = tuple(node_ids)
        self._rpdo_cob_ids = tuple(0x200 + node_id for node_id in self.node_ids)
        if len(self.node_ids) != self.n:
            raise BusConfigError(f"need {self.n} node ids, got {len(self.node_ids)}")
        self.interface, self.channel = interface, channel
        self.period = float(period)
        self.bitrate = int(bitrate)
        self.clock_name = clock
        self.heartbeat_period = float(heartbeat_period)
        self.heartbeat_timeout = heartbeat_timeout if heartbeat_timeout is not None else 3 * heartbeat_period
        self.scalings = scalings_of(robot)
        self._ipr = np.array([s.increments_per_rad for s in self.scalings])
        self._rated = np.array([s.rated_torque for s in self.scalings])
        self._units = DriveUnits(self._ipr, self._rated, np.array([j.gear_ratio for j in robot.joints]))
        window = np.broadcast_to(np.radians(2.0) if following_error_window is None
                                 else np.asarray(following_error_window, float), (self.n,))
        qs = (2.0 * robot.limits.acceleration if quick_stop_deceleration is None
              else np.broadcast_to(np.asarray(quick_stop_deceleration, float), (self.n,)))
        self.axis_configs = [AxisConfig(
            period=self.period, heartbeat_ms=round(self.heartbeat_period * 1000),
            window=round(window[i] * self._ipr[i]), timeout_ms=round(following_error_timeout * 1000),
            limits=(self.scalings[i].position_to_increments(j.lower),
                    self.scalings[i].position_to_increments(j.upper)) if software_limits else None,
            quick_stop_decel=min(INT32_MAX, round(qs[i] * self._ipr[i])),
            loss_periods=int(sync_timeout_periods)) for i, j in enumerate(robot.joints)]
        self.sdo_timeout = sdo_timeout
        #: boot() has every drive restore its factory parameters first (0x1011:1 "load", then the
        #: NMT reset): nothing a drive stored (another node's 0x1010 "save") carries over
        self.restore_factory = bool(restore_factory)

        # The simulated nodes on this bus, if any (the cell root hands them over): the master
        # steps them in its thread and, in lockstep, waits for them; alone it has its own.
        self.simulation = sim = simulation if simulation is not None else BusSimulation()
        self._lockstep = clock == "lockstep"
        sim.lockstep = self._lockstep
        sim.period = self.period
        if faults is not None:
            sim.faults = faults
        bus = open_bus(interface, channel, bitrate)
        self.clock = (LockstepClock(self.period, simulation=sim) if clock == "lockstep"
                      else RealtimeClock(self.period, late_tolerance, simulation=sim))
        self.network = CellNetwork(bus, "master", sim, bitrate, lambda: sim.lockstep)
        self.network.period = self.period
        # Count from here: what the drives sent before our bus existed never reaches us.
        sim.reset_counts()
        self._alarms = AlarmBook()
        self.alarms: queue.Queue[Alarm] = self._alarms.queue
        self.nodes: list[canopen.RemoteNode] = []
        for i, node_id in enumerate(self.node_ids):
            node = canopen.RemoteNode(node_id, object_dictionary(node_id))
            node.sdo.RESPONSE_TIMEOUT = sdo_timeout
            self.network.add_node(node)
            node.emcy.add_callback(lambda entry, axis=i + 1: self._alarms.on_emcy(axis, entry, self.time))
            # SDO requests to our drives that we did not send: another node on the bus
            self.network.subscribe(0x600 + node_id, lambda can_id, data, ts, axis=i + 1: self.supervision.foreign_sdo(axis, data, self.time))
            self.nodes.append(node)
        self.image = ProcessImage(self.n)
        self.image.subscribe(self.network, self.node_ids)
        # NMT: only the master commands it; another node's command or a node that is not
        # operational is an alarm, and fault_reset brings it back (nmt_watch)
        self.nmt_watch = NmtWatch(self._alarms, self.node_ids)
        self.network.subscribe(0x000, lambda can_id, data, ts: self.nmt_watch.on_command(data, self.time))
        for i, node_id in enumerate(self.node_ids):
            self.network.subscribe(0x700 + node_id, lambda can_id, data, ts, i=i:
                                   data and self.nmt_watch.on_heartbeat(i, data, self.time))

        # commands, and the master's own watch over what the drives do with them
        self._wanted = [sm.SWITCH_ON_DISABLED] * self.n
        self.supervision = DriveSupervision(
            self._alarms, np.array(window, dtype=float), math.ceil(following_error_timeout / self.period),
            self.heartbeat_timeout if self.heartbeat_period > 0 else 0.0)
        self._reset_phase = [0] * self.n
        self._target_inc = [0] * self.n
        # the master's own stop (stop_ramp): from the last two setpoints sent, at its deceleration
        self.stop_ramp = StopRamp([c.quick_stop_decel for c in self.axis_configs],
                                  (np.radians(STANDSTILL_DEG_S) * self._ipr).tolist(), self.period)
        self._last_sent = [0] * self.n
        self._prev_sent = [0] * self.n
        self.feedback: Feedback | None = None
        self._missing = 0          # TPDOs of the last cycle's feedback that did not arrive

        # statistics
        self._stats = BusStatistics()
        self._listeners: dict = {}
        estimate = predict_load(self.n, self.period, self.bitrate, RPDO_BYTES, TPDO_BYTES, self.heartbeat_period)
        self.load_estimate = estimate
        text = warn_if_overloaded(estimate, self.n, rpdo_bytes=RPDO_BYTES, tpdo_bytes=TPDO_BYTES,
                                  heartbeat_period=self.heartbeat_period)
        if text:
            self._stats.warnings.append(text)
        self.log = None
        self.pumping = False
        self._closed = False
        self.configured = False
        try:
            if log is not None:
                self.log = BusLog(log, channel=str(channel) if interface != "virtual" else "can0")
                self.network.taps.append(self.log)
            self.network.connect()
        except BaseException:
            self.shutdown()
            raise

    # --- lifecycle -----------------------------------------------------------------------------

    def start(self) -> Feedback:
        """boot() + configure() + enable()."""
        self.boot()
        self.configure()
        return self.enable()

    def __enter__(self) -> "CanopenMaster":
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown()

    def _steer(self, wanted: str, axes, timeout: float, done) -> Feedback:
        for a in axes:
            self._wanted[a - 1] = wanted
            self.stop_ramp.cancel(a - 1)
        cycles = max(3, math.ceil(timeout / self.period))
        fb = self.feedback
        for _ in range(cycles):
            fb = self.cycle(None)
            if all(done(fb.state[a - 1]) for a in axes):
                return fb
        for a in axes:
            state = fb.state[a - 1]
            if not done(state):
                code = self._alarms.last_code(a)
                hint = (f" (0x{code:04X} {emcy_meaning(code)}): call fault_reset() first"
                        if state.startswith("FAULT") and code else "")
                raise DriveStateError(f"axis {a} ({self.robot.joints[a - 1].name}, node {self.node_ids[a - 1]}) "
                                      f"stuck in {state} on the way to {wanted} after {timeout:g} s{hint}",
                                      a, state, wanted, code)
        return fb

    def enable(self, timeout: float = 0.5, axes=None) -> Feedback:
        """The CiA 402 enable sequence, holding the actual position; raises DriveStateError.

        First the PDO mapping is read back from every axis and compared with what
        :meth:`configure` wrote (BusConfigError naming the axis and the object when another node
        changed it)."""
        axes = self._axes(axes)
        touched = [a for a in axes if self.supervision.touched[a - 1]]
        if touched:
            self.verify_mapping(touched)
        self.supervision.enabling(axes)
        return self._steer(sm.OPERATION_ENABLED, axes, timeout, lambda s: s == sm.OPERATION_ENABLED)

    def disable(self, timeout: float = 0.5, axes=None) -> Feedback:
        """To SWITCH ON DISABLED (power off, brakes closed)."""
        axes = self._axes(axes)
        return self._steer(sm.SWITCH_ON_DISABLED, axes, timeout,
                           lambda s: s in (sm.SWITCH_ON_DISABLED, sm.FAULT))

    def quick_stop(self, axes=None, hold: bool = False) -> None:
        """From the next cycle the axes ramp down at the master's quick-stop deceleration: an
        enabled axis by the master's own setpoint ramp, then the drive's quick stop at
        standstill (see :mod:`controller.bus.stop_ramp`); an axis that does not slow down as
        commanded has power removed (0xFF24); ``hold``: it stays enabled where it stands."""
        fb = self.feedback
        for a in self._axes(axes):
            i = a - 1
            if (fb is not None and fb.state[i] == sm.OPERATION_ENABLED and self._wanted[i] == sm.OPERATION_ENABLED
                    and self.configured):
                velocity = (self._last_sent[i] - self._prev_sent[i]) / self.period
                self.stop_ramp.start(i, self._last_sent[i], velocity, ramp=True, hold=hold)
            else:
                self._wanted[i] = sm.QUICK_STOP_ACTIVE

    def fault_reset(self, axes=None, timeout: float = 0.5) -> Feedback:
        """Fault reset (bit-7 edges) of those ``axes`` in FAULT, which end in SWITCH ON DISABLED
        (enable them again with :meth:`enable`); clears the active alarms of all ``axes``.
        Runs cycles: call it from the thread that cycles. Raises DriveStateError if a fault
        persists."""
        axes = self._axes(axes)
        if self.configured and self.nmt_watch.recover(self, axes):
            self.cycle(None)                     # their TPDOs again, before looking at states
        fb = self.feedback if self.feedback is not None else self.cycle(None)
        faulted = [a for a in axes if fb.state[a - 1].startswith("FAULT")]
        for a in faulted:
            self._reset_phase[a - 1] = 1
        if faulted:
            fb = self._steer(sm.SWITCH_ON_DISABLED, faulted, timeout, lambda s: not s.startswith("FAULT"))
        self._alarms.clear(axes)
        self.supervision.reset(axes)
        for a in axes:
            self._reset_phase[a - 1] = 0
        return fb

    def _axes(self, axes) -> list[int]:
        if axes is None:
            return list(range(1, self.n + 1))
        axes = [int(axes)] if np.isscalar(axes) else [int(a) for a in axes]
        bad = [a for a in axes if not 1 <= a <= self.n]
        if bad:
            raise ValueError(f"axes must be 1..{self.n}, got {bad}")
        return axes

    def check_open(self) -> None:
        if self._closed:
            raise BusConfigError(f"the master of channel {self.channel!r} is shut down; create a new one")

    # --- the cycle -----------------------------------------------------------------------------

    def _idle(self, seconds: float) -> None:
        """Realtime, between cycles: handle frames (heartbeats, EMCY) until ``seconds`` pass."""
        self.network.pump_until(_never, seconds, poll=seconds)

    def _controlword(self, i: int, state: str) -> int:
        wanted = self._wanted[i]
        if self._reset_phase[i]:
            if state.startswith("FAULT"):
                self._reset_phase[i] = 1 if self._reset_phase[i] == 2 else 2
                return sm.CW_FAULT_RESET if self._reset_phase[i] == 2 else sm.CW_DISABLE_VOLTAGE
            return sm.CW_DISABLE_VOLTAGE
        if wanted == sm.QUICK_STOP_ACTIVE:
            if state == sm.SWITCH_ON_DISABLED:
                self._wanted[i] = sm.SWITCH_ON_DISABLED
                return sm.CW_DISABLE_VOLTAGE
            return sm.CW_QUICK_STOP
        return sm.controlword_towards(state, wanted)

    def cycle(self, q_target=None, torque_offset=None) -> Feedback:
        """One interpolation period: RPDOs with ``q_target`` (6,) [rad], SYNC, TPDOs -> Feedback.

        ``None`` holds the previous targets. Axes not in OPERATION ENABLED are sent their
        actual position. ``torque_offset`` (6,) [N m at the joint]: the model's torque for this
        setpoint, sent as 0x60B2 (per mille of the rated motor torque, clipped to INT16) for the
        drives to add to their loops (feed-forward); ``None`` sends 0.
        """
        self.check_open()
        if not self.configured:
            raise BusConfigError("cycle() before configure(): call start() (boot, configure, enable) first")
        if q_target is not None:
            self._target_inc = self._units.increments(q_target)
        offsets = self._units.torque_offsets(torque_offset)
        jitter, late = self.clock.wait(self._idle if self.pumping else time.sleep)
        fb = self.feedback
        states = fb.state if fb is not None else (sm.SWITCH_ON_DISABLED,) * self.n
        net = self.network
        t0 = self.clock.time
        net.floor = t0
        bits_before = net.tx_bits + net.rx_bits
        worst_before = net.tx_bits_worst + net.rx_bits_worst
        sent_targets, rpdos = [], []
        pack, targets, position = RPDO1.pack, self._target_inc, self.image.position
        plain = not any(self._reset_phase)       # no fault reset under way
        ramping = self.stop_ramp.ramping
        for i, cob_id in enumerate(self._rpdo_cob_ids):
            state = states[i]
            if state == _ENABLED and ramping[i]:
                target, still = self.stop_ramp.next_target(i, self.image.velocity[i])
                # done only where it stands at its setpoint: one that cannot get there is left
                # to the drive's following-error supervision (0x8611), not switched off unseen
                still = still and abs(target - position[i]) <= self.axis_configs[i].window
                targets[i], offset = target, 0
                if still:      # standing: disabled, as a quick stop ends (nothing of the drive's used)
                    if not self.stop_ramp.hold[i]:            # (unless held for a retract)
                        self._wanted[i] = sm.SWITCH_ON_DISABLED
                    self.stop_ramp.cancel(i)
            elif state == _ENABLED:
                target, offset = targets[i], offsets[i]
            else:  # hold the actual position, also for the cycles after enabling
                target = targets[i] = position[i]
                offset = 0
            sent_targets.append(target)
            # steered plainly (no reset, no quick stop): the controlword is a table look-up
            cw = _TOWARDS.get((state, self._wanted[i])) if plain else None
            if cw is None:
                cw = self._controlword(i, state)
            rpdos.append((cob_id, pack(cw, target, offset)))
        self._prev_sent, self._last_sent = self._last_sent, sent_targets
        if self._send_cycle(rpdos):
            self.settle(f"SYNC of cycle {self._stats.cycles}")
        else:
            # realtime: TPDOs normally follow SYNC within a fraction of a millisecond; give them
            # half a period, leaving the caller the other half (late ones count as stale)
            wait = (min(self.clock.deadline_remaining() - 0.0005, 0.5 * self.period)
                    if isinstance(self.clock, RealtimeClock) else 1.0)
            if self.pumping:
                self.network.pump_until(self.image.all_in, max(wait, 0.0))
            else:
                self.image.complete.wait(max(wait, 0.0))
        self.clock.advance()
        fb, self._missing = self._units.feedback(self.image, sent_targets, self.clock.time, self._stats.cycles, late)
        if any(self.stop_ramp.watched):
            for i in self.stop_ramp.watch(fb.state, fb.fresh, self.image.velocity):
                self._wanted[i] = sm.SWITCH_ON_DISABLED       # power off: the brake closes
                self._alarms.raise_alarm(Alarm(i + 1, STOP_NOT_SLOWING, f"{emcy_meaning(STOP_NOT_SLOWING)} (at "
                                               f"{math.degrees(abs(fb.velocity[i])):.0f} deg/s)", self.time, "master"))
        self.supervision.after_cycle(self._wanted, states, fb, self.time)
        self.feedback = fb
        s = self._stats
        s.cycles += 1
        capacity = self.period * self.bitrate
        s.bits += net.tx_bits + net.rx_bits - bits_before
        s.load = (net.tx_bits + net.rx_bits - bits_before) / capacity
        s.load_worst = (net.tx_bits_worst + net.rx_bits_worst - worst_before) / capacity
        s.missing_tpdos += self._missing
        self.supervision.check_heartbeats(self.network.bus_time if self._lockstep else self.network.stamp(0),
                                          self.image.last_heartbeat, self.time)
        return fb
