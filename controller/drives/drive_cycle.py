"""What the drive set does on its drives' clock: SYNC, axis steps, event-driven PDOs, heartbeats.

One part of a :class:`~controller.drives.drive_set.DriveSet`, run under its lock. A SYNC latches
the cyclic set-points and synchronous RPDOs of every drive, steps the axis bank where SYNC paces
it (:mod:`controller.drives.drive_clock`) and sends the synchronous TPDOs (types 0-240); between
SYNCs, :meth:`DriveCycle.advance` (called on every frame and, alone on wall time, by the service
thread) runs the free-running axis steps and the event-driven TPDOs (types 254/255: on change,
inhibit time, event timer) that have fallen due, so nothing is polled.
"""

from __future__ import annotations

import math
import time

import numpy as np

from controller.drives.drive_clock import DriveClock
from controller.drives.plant import RigidBodyBank
from controller.fieldbus.cia402 import SW_BRAKE_OPEN

#: EMCY of a holding brake that does not hold (manufacturer-specific range of CiA 301).
BRAKE_FAULT_CODE = 0xFF10
#: The drives' control cycle [s] where the EDS gives none (0x2012 [us]).
DEFAULT_CYCLE = 0.001


class DriveCycle:
    """SYNC handling, axis steps and event-driven TPDOs of one drive set."""

    def __init__(self, drive_set, period: float, cycle: float = DEFAULT_CYCLE):
        self.drive_set = drive_set
        self.clock = DriveClock(period, cycle)
        self.event_nodes: list = []     # the drives with event-driven TPDOs (see layouts_changed)
        self._offset_values: dict = {}  # (node id, raw 0x60B2) -> its value (see _torque_offset)
        self._offsets: list | None = None   # the 0x60B2 values the bank's offset was made of,
        self._offset_nm = None              # and that offset [N m]

    def layouts_changed(self) -> None:
        """A drive read its PDO layouts anew: which drives have event-driven TPDOs now."""
        self.event_nodes = [node for node in self.drive_set.nodes if node.image.event_tpdos]

    # --- SYNC --------------------------------------------------------------------------------

    def on_sync(self, timestamp: float) -> None:
        """Latch, step where SYNC paces the axes, heartbeats, synchronous TPDOs."""
        ds = self.drive_set
        self.advance(timestamp)
        nodes = ds.nodes
        for node in nodes:
            if node.nmt_state == 5:
                node.latch(timestamp)
        if self.clock.on_sync(timestamp, ds.co_simulated):
            self.step(timestamp, at_sync=True)
            if self.event_nodes:
                self.send_events(timestamp)
        if ds.simulation.lockstep:
            self.heartbeats(timestamp)
        elif ds.co_simulated:
            self.heartbeats(time.time())   # at SYNC, not in a wake-up of their own
        frames: list = []
        for node in nodes:
            node.image.tpdo_frames(frames)
        ds.network.send_frames(frames)

    # --- the drives' own time ------------------------------------------------------------------

    def advance(self, now: float) -> None:
        """Run what has fallen due by ``now``: free-running axis steps, event-driven TPDOs."""
        clock = self.clock
        co_simulated = self.drive_set.co_simulated
        if not co_simulated:
            clock.catch_up(now)
            due = clock.free_step_due(co_simulated)
            while due is not None and due <= now:
                self.step(clock.next_step, at_sync=False)
                due = clock.free_step_due(co_simulated)
        if self.event_nodes:
            self.send_events(now)

    def next_due(self) -> float | None:
        """When :meth:`advance` next has something to do (None: only frames bring work)."""
        due = [self.clock.free_step_due(self.drive_set.co_simulated)]
        due += [node.image.event_due() for node in self.event_nodes]
        due = [d for d in due if d is not None]
        return min(due) if due else None

    def send_events(self, now: float) -> None:
        """The event-driven TPDOs whose data changed or whose event timer ran out."""
        if not self.event_nodes:
            return
        frames: list = []
        for node in self.event_nodes:
            node.image.event_frames(now, frames)
        if frames:
            self.drive_set.network.send_frames(frames)

    # --- one axis step -------------------------------------------------------------------------

    def step(self, t: float, at_sync: bool) -> None:
        """One interpolation period of every axis, from ``t``: demands, the bank, actual values."""
        ds = self.drive_set
        nodes = ds.nodes
        bank = ds.bank
        rigid = isinstance(bank, RigidBodyBank)
        substeps = self.clock.substeps
        targets, powered, blocked, offsets = [], [], [], []
        for node, q in zip(nodes, bank.q.tolist()):
            servo = node.servo
            targets.append(servo.demand(q, t, at_sync, substeps))
            powered.append(node.power.powered)
            blocked.append(servo.blocked)
            if rigid:   # CSP with torque feed-forward: 0x60B2 (per mille of rated) added to the loop
                offsets.append(self._torque_offset(node) if servo.mode == 8 else 0)
        torque = None if not ds.torque_axes else np.array(
            [math.nan if node.servo.torque_demand is None else node.servo.torque_demand for node in nodes])
        if rigid and (offsets != self._offsets or bank.offset is not self._offset_nm):
            self._offsets = offsets          # (a standing arm's stay the same)
            bank.offset = self._offset_nm = np.array(offsets, dtype=float) * ds.offset_nm
        bank.step(np.array(targets), np.array(powered), np.array(blocked) if any(blocked) else None, torque)
        measured = bank.measured_torque() if rigid else bank.torque
        released = self._brakes_released(bank, powered)
        profile_time = self.clock.plant_time + self.clock.period
        for node, q, w, tau, sat, rated, release in zip(nodes, bank.q.tolist(), bank.w.tolist(), measured.tolist(),
                                                        bank.saturated.tolist(), ds.rated, released):
            node.power.brake_status = SW_BRAKE_OPEN if release else 0   # statusword bit 14
            node.servo.settle(q, w, tau, sat, rated, t, profile_time)
        if rigid and np.count_nonzero(bank.brake_failed):
            for i in np.flatnonzero(bank.brake_slipping):
                nodes[i].fault(BRAKE_FAULT_CODE, t)
        self.clock.stepped(t, any(powered) or any(node.power.powered for node in nodes))
        if not at_sync and self.event_nodes:
            self.send_events(t)

    def _torque_offset(self, node) -> int:
        """0x60B2 of ``node`` (as its ``read_int`` gives it), decoded once per raw value: the
        feed-forward a controller sends changes while it moves, and stands still at rest."""
        store = node.data_store.get(0x60B2)
        raw = store.get(0) if store is not None else None
        if type(raw) is not bytes:
            return node.read_int(0x60B2, 0)
        cache = self._offset_values
        key = (node.id, raw)
        value = cache.get(key)
        if value is None:
            if len(cache) > 4096:       # (a moving axis sends new values: bounded memory)
                cache.clear()
            value = cache[key] = node.read_int(0x60B2, 0)
        return value

    @staticmethod
    def _brakes_released(bank, powered: list[bool]) -> list[bool]:
        """Per axis, whether its drive reports the holding brake released this period (statusword
        bit 14): the dynamics plant's brakes as they are (closed until the release time after
        enabling; a failed brake still counts as closed, it is engaged but does not hold); the
        inertia plant models no brake, so its drives report their brake output, released exactly
        while the power stage is on."""
        if isinstance(bank, RigidBodyBank):
            return (~bank.brake_closed).tolist()
        return powered

    # --- heartbeats ----------------------------------------------------------------------------

    def heartbeats(self, now: float) -> None:
        ds = self.drive_set
        for node in ds.nodes:
            period = node.heartbeat_time
            if period <= 0:
                continue
            watch = node.watchdogs
            due = watch.next_heartbeat
            if due is None or now >= due:
                ds.network.send_message(0x700 + node.id, bytes([node.nmt_state]))
                watch.next_heartbeat = now + period if due is None or now - due >= period else due + period
