"""Six emulated drives on one network connection: ``emulate_drives(robot, ...)``.

The drive set owns the canopen Network the six :class:`~controller.drives.emulated_drive.EmulatedDrive`
nodes share and the vectorised :class:`~controller.drives.axis.AxisBank` (or the arm's
:class:`~controller.drives.plant.RigidBodyBank`) their axes move in, handles NMT (boot-up on
power-on and on reset) and hands SYNC, the axis steps, event-driven PDOs and heartbeats to its
:class:`~controller.drives.drive_cycle.DriveCycle`, on the drives' own clock: in lockstep at the
frames' simulated timestamps, alone in wall time from a small service thread that wakes when the
next step, event timer or watchdog falls due. Frames are received in the drives' own Notifier
thread, except while a master co-simulates them (:meth:`DriveSet.co_simulate`).
"""

from __future__ import annotations

import math
import threading
import time

import canopen
import numpy as np

from controller.drives.axis import AxisBank, AxisParameters
from controller.drives.drive_cycle import DEFAULT_CYCLE, DriveCycle
from controller.drives.plant import RigidBodyBank
from controller.drives.emulated_drive import EmulatedDrive
from controller.fieldbus.eds import object_dictionary
from controller.drives.cia402_modes import drive_mechanics, profile_defaults
from controller.fieldbus.network import CYCLIC_PRIORITY, CellNetwork, open_bus, set_thread_priority
from controller.fieldbus.simulation import BusSimulation
from controller.drives.switches import switches_of
from controller.fieldbus.scaling import AxisScaling

DEFAULT_NODE_IDS = (1, 2, 3, 4, 5, 6)
#: SCHED_FIFO priority of the plant's threads (just below the master's cyclic task).
PLANT_PRIORITY = CYCLIC_PRIORITY - 1
#: How often the realtime service thread sends due heartbeats and checks for a lost SYNC [s].
SERVICE_INTERVAL = 0.005
#: The shortest wake-up of the service thread [s] (an axis step or event timer falling due).
MIN_SERVICE_INTERVAL = 0.0002
#: While a realtime master steps the drives in its cyclic thread (co-simulation), heartbeats go
#: out at SYNC and the service thread is only the fallback for a master that stalls: it sleeps
#: until the first heartbeat, life-guarding end or SYNC-loss window end falls due (then a lost
#: SYNC is caught when the window ends), and at most this long [s].
CO_SIMULATED_SERVICE_INTERVAL = 0.1
DEFAULT_FE_WINDOW = math.radians(5.0)   # drive's factory following error window at the joint
#: The plants an emulated drive set can run: each axis a lone inertia (no gravity, no coupling),
#: or the arm's rigid-body dynamics with friction, payload and holding brakes.
PLANTS = ("inertia", "dynamics")


def factory_settings(joint, scaling: AxisScaling) -> dict:
    """The objects an axis powers up with: its mechanics, limits and a safe window."""
    motor, shaft = scaling.gear_fraction()
    lower = scaling.position_to_increments(joint.lower)
    upper = scaling.position_to_increments(joint.upper)
    return {
        (0x608F, 1): joint.encoder_increments, (0x608F, 2): 1,
        (0x6091, 1): motor, (0x6091, 2): shaft,
        (0x607D, 1): lower, (0x607D, 2): upper,
        (0x6065, 0): round(DEFAULT_FE_WINDOW * scaling.increments_per_rad),
        (0x6085, 0): min(0x7FFFFFFF, round(2.0 * joint.max_acceleration * scaling.increments_per_rad)),
    }


def factory_of(joint, scaling: AxisScaling) -> dict:
    """Every value an axis's drive takes at power-up besides its EDS defaults:
    ``{(index, sub): int}`` (what a restore of the factory parameters returns to)."""
    return {**factory_settings(joint, scaling), **profile_defaults(joint, scaling)}


class DriveSet:
    """The six drives of a cell. Use :func:`emulate_drives` (a context manager).

    ``drives[axis]`` (1-based) is an :class:`EmulatedDrive`; ``faults`` the channel's
    :class:`~controller.fieldbus.faults.FaultInjector`.
    """

    def __init__(self, robot, interface: str = "virtual", channel="cell", *,
                 node_ids=DEFAULT_NODE_IDS, bitrate: int = 1_000_000, start_position=None,
                 parameter_dir=None, plant: str = "inertia", payload=None, friction: bool = True,
                 observer=None, taps=(), simulation: BusSimulation | None = None):
        if plant not in PLANTS:
            raise ValueError(f"plant must be one of {', '.join(PLANTS)}, got {plant!r}")
        self.plant = plant
        self._payload, self._friction = payload, friction
        self.robot = robot
        self.interface, self.channel = interface, channel
        self.node_ids = tuple(node_ids)
        self.parameter_dir = parameter_dir
        if len(self.node_ids) != len(robot.joints):
            raise ValueError(f"need {len(robot.joints)} node ids, got {len(self.node_ids)}")
        self._lock = threading.RLock()
        q0 = np.asarray(robot.description.home if start_position is None else start_position, dtype=float)
        if q0.shape != (len(robot.joints),):
            raise ValueError(f"start_position must be ({len(robot.joints)},) joint angles [rad], got shape {q0.shape}")
        #: What a master on this bus may step (hand it to the master: ``simulation=``)
        self.simulation = simulation if simulation is not None else BusSimulation()
        bus = open_bus(interface, channel, bitrate)
        try:
            self._observer = observer
            self._taps = tuple(taps)
            self._start(robot, bus, bitrate, q0)
        except BaseException:
            bus.shutdown()
            self.simulation.leave(self)
            raise

    def _start(self, robot, bus, bitrate: int, q0: np.ndarray) -> None:
        interface, channel = self.interface, self.channel
        #: a master steps the drives in its own thread (and sends SYNC every period)
        self.co_simulated = False
        self.simulation.join(self)
        self.scalings = [AxisScaling.of_joint(j) for j in robot.joints]
        params = [AxisParameters.of_joint(j) for j in robot.joints]
        if self.plant == "dynamics":
            from controller.robot.dynamics import NO_PAYLOAD
            self.bank = RigidBodyBank.of_robot(robot, params, 0.004, self._payload or NO_PAYLOAD,
                                               friction=self._friction)
        else:
            self.bank = AxisBank(params, 0.004)
        self.bank.reset(q0)
        self.rated = [j.drive.rated_torque for j in robot.joints]
        self.offset_nm = np.array([j.drive.rated_torque * j.gear_ratio / 1000.0 for j in robot.joints])
        self.network = CellNetwork(bus, "drives", self.simulation, bitrate, lambda: self.simulation.lockstep)
        self.network.taps.extend(self._taps)   # (a bus log sees the frames from the first boot-up on)
        self.nodes: list[EmulatedDrive] = []
        self.torque_axes: set[int] = set()      # axes in cyclic synchronous torque (0-based)
        switches = switches_of(robot)
        for i, (node_id, joint, scaling) in enumerate(zip(self.node_ids, robot.joints, self.scalings)):
            od = object_dictionary(node_id)
            factory = factory_of(joint, scaling)
            node = EmulatedDrive(node_id, i, od, factory, scaling.increments_per_rad,
                                 parameter_dir=self.parameter_dir,
                                 **drive_mechanics(joint, scaling, self.bank.params[i], switches[i]))
            node.attach(self)
            if self._observer is not None:   # before the boot-up: no change after it goes unreported
                node.observer = self._observer
            self.network.add_node(node)
            self.network.subscribe(0x200 + node_id, node.on_rpdo)
            self.nodes.append(node)
        cycle_us = self.nodes[0].read_int(0x2012, 0) if 0x2012 in self.nodes[0].object_dictionary else 0
        #: SYNC, the axis steps and event-driven PDOs on the drives' own clock
        self.cycle = DriveCycle(self, self.bank.period, cycle_us * 1e-6 if cycle_us else DEFAULT_CYCLE)
        self.network.subscribe(0x000, self._on_nmt)
        self.network.subscribe(0x080, self._on_sync)
        self._last_frame_time = 0.0
        self._fault_generation = self.simulation.faults.generation
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._closed = False
        self.network.connect()
        with self._lock:
            for node in self.nodes:
                self.network.send_message(0x700 + node.id, b"\x00")  # power-on boot-up
        self._thread = threading.Thread(target=self._service, name=f"drives-{channel}", daemon=True)
        self._thread.start()

    # --- access ------------------------------------------------------------------------------

    def __getitem__(self, axis: int) -> EmulatedDrive:
        if not 1 <= axis <= len(self.nodes):
            raise IndexError(f"axis must be 1..{len(self.nodes)}, got {axis}")
        return self.nodes[axis - 1]

    def __len__(self) -> int:
        return len(self.nodes)

    @property
    def positions(self) -> np.ndarray:
        """(6,) actual joint positions of the axis models [rad]."""
        return self.bank.q.copy()

    @property
    def states(self) -> tuple[str, ...]:
        return tuple(n.state for n in self.nodes)

    @property
    def lock(self):
        """Held while a frame or the realtime service tick changes the drives."""
        return self._lock

    @property
    def faults(self):
        """The channel's FaultInjector (the same object as the master's ``faults``)."""
        return self.simulation.faults

    def now(self) -> float:
        """Bus time: the last frame's (lockstep), or the wall clock."""
        return self._last_frame_time if self.simulation.lockstep else time.time()


    # --- the physical arm (dynamics plant only) -----------------------------------------------

    def _rigid(self, what: str) -> RigidBodyBank:
        if not isinstance(self.bank, RigidBodyBank):
            raise ValueError(f"{what} needs the dynamics plant (plant='dynamics'); this drive set "
                             "runs the inertia-only plant")
        return self.bank

    def set_payload(self, payload) -> None:
        """What is on the flange (a :class:`~controller.robot.dynamics.Payload`)."""
        with self._lock:
            self._rigid("a payload").set_payload(payload)

    def set_wrench(self, wrench, point=(0.0, 0.0, 0.0)) -> None:
        """An external wrench ``[fx, fy, fz, mx, my, mz]`` [N, N m, world axes] on the arm at
        ``point`` (3,) [m] of the flange frame (a collision); None removes it."""
        with self._lock:
            bank = self._rigid("an external wrench")
            if wrench is None:
                bank.wrench = None
                return
            w = np.asarray(wrench, dtype=float)
            p = np.asarray(point, dtype=float)
            if w.shape != (6,) or p.shape != (3,) or not (np.all(np.isfinite(w)) and np.all(np.isfinite(p))):
                raise ValueError("a wrench is 6 finite numbers [N, N m] at a point of 3 finite numbers [m]")
            bank.wrench, bank.wrench_point = w, p

    @property
    def brakes_closed(self) -> tuple[bool, ...]:
        """Per axis: its holding brake is closed (the inertia plant has no brakes: there an axis
        counts as braked while its drive is not powered, and it simply stands)."""
        bank = self.bank
        if isinstance(bank, RigidBodyBank):
            return tuple(bool(b) for b in bank.brake_closed)
        return tuple(not n.powered for n in self.nodes)

    # --- called by the drives ------------------------------------------------------------------

    def hold_axis(self, i: int) -> None:
        """An axis is enabled: it holds where it stands, and the axes step from now on."""
        self.bank.r[i] = self.bank.q[i]
        self.bank.w[i] = 0.0
        self.bank.z[i] = 0.0
        self.cycle.clock.arm(self.now())

    def axis_position(self, i: int) -> float:
        return float(self.bank.q[i])

    def axis_velocity(self, i: int) -> float:
        return float(self.bank.w[i])

    def axis_reference(self, i: int) -> float:
        return float(self.bank.r[i])

    def period_changed(self, period: float) -> None:
        if abs(period - self.bank.period) > 1e-12:
            self.bank.set_period(period)
            self.cycle.clock.set_period(period)
            self.simulation.period = period
            self.network.period = period

    # --- frames --------------------------------------------------------------------------------

    def _on_nmt(self, can_id: int, data: bytearray, timestamp: float) -> None:
        if len(data) < 2:
            return
        command, target = data[0], data[1]
        with self._lock:
            self.frame_arrived(timestamp)
            for node in self.nodes:
                if target in (0, node.id) and node.nmt_command(command, timestamp):
                    self.network.send_message(0x700 + node.id, b"\x00")

    def frame_arrived(self, timestamp: float) -> None:
        """Any frame for the drives at ``timestamp`` (under the lock): bus time moves on, and
        what fell due on the drives' clock before it runs first."""
        if timestamp > self._last_frame_time:
            self._last_frame_time = timestamp
            self.network.floor = timestamp
        cycle = self.cycle
        if not self.co_simulated or cycle.event_nodes:   # (else the co-simulating master's SYNC
            cycle.advance(timestamp)                     # steps the axes: nothing falls due)

    def _on_sync(self, can_id: int, data: bytearray, timestamp: float) -> None:
        with self._lock:
            self._last_frame_time = timestamp
            self.network.floor = timestamp
            faults = self.faults
            if faults.generation != self._fault_generation:   # cleared: the obstacle is gone,
                self._fault_generation = faults.generation     # the brake repaired
                if isinstance(self.bank, RigidBodyBank):
                    self.bank.wrench = None
                    self.bank.brake_failed[:] = False
            if faults.active:
                for axis, kind in faults.take_drive_faults():
                    self._inject(axis, kind, timestamp)
            self.cycle.on_sync(timestamp)

    def _inject(self, axis: int, kind: str, now: float) -> None:
        node = self[axis]
        if kind == "following_error":
            node.servo.blocked = True
        elif kind == "encoder":
            node.fault(0x7305, now)
        elif kind == "overcurrent":
            node.fault(0x2310, now)
        elif kind == "brake" and isinstance(self.bank, RigidBodyBank):
            self.bank.brake_failed[axis - 1] = True   # (the inertia plant has no gravity to sag)
        elif kind == "collision" and isinstance(self.bank, RigidBodyBank):
            bank = self.bank
            point, force, direction = self.faults.collision
            point = self.robot.flange2tcp[:3, 3] if point is None else np.asarray(point, dtype=float)
            if direction is None:
                tool = np.eye(4)
                tool[:3, 3] = point
                v = self.robot.jacobian(bank.q, tool)[:3] @ bank.w      # TCP velocity [m/s]
                speed = float(np.linalg.norm(v))
                direction = -v / speed if speed > 1e-3 else np.array([0.0, 0.0, -1.0])
            bank.wrench = np.concatenate([force * np.asarray(direction, dtype=float), np.zeros(3)])
            bank.wrench_point = point

    def _service_interval(self) -> float:
        """The service thread's wake-up interval [s] (see :data:`CO_SIMULATED_SERVICE_INTERVAL`)."""
        if self.simulation.lockstep:
            return CO_SIMULATED_SERVICE_INTERVAL   # (bus time is simulated: nothing to watch)
        if not self.co_simulated:
            with self._lock:
                due = self.cycle.next_due()
            if due is None:
                return SERVICE_INTERVAL
            return max(MIN_SERVICE_INTERVAL, min(SERVICE_INTERVAL, due - time.time()))
        with self._lock:
            due = [d for d in (n.watchdogs.due() for n in self.nodes) if d is not None]
        if not due:
            return CO_SIMULATED_SERVICE_INTERVAL
        # a hair after the first due time, so that the check finds it due
        return max(SERVICE_INTERVAL, min(CO_SIMULATED_SERVICE_INTERVAL, min(due) - time.time() + 0.0005))

    def _service(self) -> None:
        """Realtime only: heartbeats, the watchdogs and (alone) the drives' own cycle on wall-clock time."""
        while not self._stop.wait(self._service_interval()):
            if self.simulation.lockstep:
                continue
            with self._lock:
                if self._closed:
                    return
                now = time.time()
                for node in self.nodes:
                    node.watchdogs.check(now)
                self.cycle.heartbeats(now)
                if not self.co_simulated:
                    self.cycle.advance(now)

    # --- lockstep co-simulation -------------------------------------------------------------

    def co_simulate(self, on: bool) -> None:
        """Lockstep: hand the drives' reception to the master's thread (:meth:`pump`) or take
        it back into the drives' own receive thread. In simulated time nothing is lost: the
        drives still handle every frame, in order, as they arrive on their bus."""
        with self._lock:
            if on and not self.co_simulated and not self._closed:
                self.network.stop_receiving()
                self.co_simulated = True
                if not self.simulation.lockstep and self._thread is not None and self._thread.native_id:
                    # a realtime master steps the drives in its cyclic thread; their heartbeats and
                    # SYNC watchdog must not be starved by other work either
                    set_thread_priority(PLANT_PRIORITY, self._thread.native_id)
            elif not on and self.co_simulated:
                self.co_simulated = False
                if not self._closed:
                    self.network.connect()

    def pump(self) -> int:
        """Handle the frames waiting on the drives' bus (co-simulation); returns how many."""
        with self._lock:
            if not self.co_simulated or self._closed:
                return 0
            return self.network.pump_available()

    # --- lifecycle -----------------------------------------------------------------------------

    def shutdown(self) -> None:
        """Stop the service thread and the network (idempotent)."""
        if self._closed:
            return
        with self._lock:
            self._closed = True
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self.network.disconnect()
        self.simulation.leave(self)

    def __enter__(self) -> "DriveSet":
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown()


def emulate_drives(robot, interface: str = "virtual", channel="cell", **options) -> DriveSet:
    """Six emulated CiA 402 drives (nodes 1..6) on ``channel``, powered on (boot-ups sent).

    Use as a context manager; options: ``node_ids``, ``bitrate``, ``start_position`` (6,) rad
    (default the robot's home), ``parameter_dir`` (folder of the parameters stored with 0x1010;
    default the user's state directory, see :mod:`controller.drives.storage`), ``plant``
    (``"inertia"``, the default: each axis a lone inertia; ``"dynamics"``: the arm's rigid-body
    dynamics with friction and holding brakes, :mod:`controller.drives.plant`), ``payload`` (a
    :class:`~controller.robot.dynamics.Payload` on the flange, dynamics only), ``friction``.
    """
    return DriveSet(robot, interface, channel, **options)
