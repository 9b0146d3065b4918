"""Bringing the drives up and down: NMT boot, SDO configuration, mapping read-back, SDO
sessions, shutdown.

Everything the master does over SDO and NMT outside the cycle (shutdown included), and the
lockstep wait for the simulated nodes that these steps (and the cycle) end with. Kept apart
from the cycle because it runs on other terms: in python-can's Notifier thread or an
:class:`SdoSession`'s, at the drives' pace rather than the clock's. :class:`Commissioning` is
a base of :class:`~controller.bus.master.CanopenMaster` and works on the parts its
``__init__`` builds.
"""

from __future__ import annotations

import math

from controller.bus.config import configure_axis, mapping_problem, restore_factory
from controller.errors import BusConfigError, BusTimeoutError
from controller.fieldbus import cia402 as sm

LOCKSTEP_WAIT = 5.0   # [s] wall-clock guard: drives that never settle are broken, not slow


class Commissioning:
    """Boot, configuration, SDO access and shutdown of the master's drives."""

    def _waits_for_simulation(self) -> bool:
        """Lockstep with simulated nodes, or co-simulating them: a cycle ends when they settled."""
        sim = self.simulation
        return sim.stepping or (self._lockstep and sim.has_nodes)

    def _send_cycle(self, rpdos: list) -> bool:
        """A cycle's ``rpdos`` ``(cob_id, data)`` and its SYNC sent; whether the cycle ends when
        the simulation settled (:meth:`settle`; else the caller waits for the TPDOs)."""
        net, sim, settles = self.network, self.simulation, self._waits_for_simulation()
        if settles and sim.stepping and not sim.faults.active:
            # co-simulated, nothing injected: no frame is handled before settle(), so the SYNC
            # goes out with the RPDOs (the same frames, stamps and order, one send less)
            self.image.new_cycle(signal=False)
            net.send_frames(rpdos + [(0x080, b"")])
            return True
        net.send_frames(rpdos)
        self.image.new_cycle(signal=not (settles or self.pumping))   # (else nobody waits on it)
        self.clock.before_sync(net)        # the simulation's SYNC jitter, when one is injected
        net.send_message(0x080, b"")
        return settles

    def settle(self, what: str) -> None:
        """Wait until the simulated nodes processed all we sent and we got all they sent."""
        if self._waits_for_simulation():
            sim = self.simulation
            if sim.stepping:
                settled = sim.settle(self.network.pump_available, LOCKSTEP_WAIT)
            elif self.pumping:
                settled = self.network.pump_until(sim.settled, LOCKSTEP_WAIT)
            else:
                settled = sim.wait_settled(LOCKSTEP_WAIT)
            if not settled:
                raise BusTimeoutError(f"lockstep: the emulated drives did not finish processing {what} "
                                      f"within {LOCKSTEP_WAIT:g} s (wall clock)")

    def boot(self, timeout: float = 2.0) -> None:
        """NMT reset node to all drives, then wait for every boot-up message."""
        self.check_open()
        self.nmt_watch.watching = False          # the boot-ups that follow are ours
        if self.restore_factory:
            for i, node in enumerate(self.nodes):
                restore_factory(node, i + 1, self.robot.joints[i])
        self.image.expect_boot()
        self.network.nmt.send_command(0x81)
        self.settle("the NMT reset")
        if not self.image.all_booted.wait(0 if self._lockstep and self.simulation.has_nodes else timeout):
            missing = [i + 1 for i, b in enumerate(self.image.booted) if not b]
            raise BusTimeoutError(
                f"no boot-up from axis {', '.join(map(str, missing))} (node "
                f"{', '.join(str(self.node_ids[a - 1]) for a in missing)}) within {timeout:g} s after "
                "NMT reset; check that the drives are powered and on this channel", missing[0])

    def configure(self) -> None:
        """SDO configuration and PDO mapping of every drive, then NMT start."""
        self.check_open()
        for i, node in enumerate(self.nodes):
            configure_axis(node, i + 1, self.robot.joints[i], self.scalings[i], self.axis_configs[i])
        self.network.nmt.send_command(0x01)
        self.settle("the NMT start")
        self.configured = True
        self.nmt_watch.watching = True
        # lockstep: the cycle grid continues after the configuration's frames; realtime: from 0
        start = math.ceil(self.network.bus_time / self.period + 1e-9) * self.period if self._lockstep else 0.0
        self.clock.rebase(start)
        self.supervision.restart_heartbeats()
        self._wanted = [sm.SWITCH_ON_DISABLED] * self.n
        if not self._lockstep or self.simulation.has_nodes:
            # Cycles read their answers in the caller's thread: one thread hand-over fewer per
            # cycle, and (lockstep) frames handled in a fixed order. Realtime: between cycles
            # too, while waiting for the next deadline.
            self.network.stop_receiving()
            self.pumping = True
            # Co-simulation: the simulated nodes' frames are handled in this thread too, so a
            # cycle needs no thread hand-over at all (and no OS scheduling between them).
            self.simulation.co_simulate(True)

    def sdo(self, axis: int):
        """A context manager giving canopen's SDO client of ``axis`` (1-based), usable also
        between lockstep cycles: ``with master.sdo(3) as sdo: code = sdo[0x603F].raw``."""
        return SdoSession(self, self._axes(axis)[0])

    def verify_mapping(self, axes=None) -> list[str]:
        """Read back the configuration of ``axes`` over SDO; where another node changed it,
        configure the axis again. Returns what was found and restored; raises BusConfigError
        when an axis cannot be restored."""
        if not self.configured:
            return []
        axes = self._axes(axes)
        restored = []
        with SdoSession(self, axes[0]):
            for a in axes:
                node = self.nodes[a - 1]
                where = f"axis {a} ({self.robot.joints[a - 1].name}, node {node.id})"
                problem = mapping_problem(node)
                if problem is not None:
                    configure_axis(node, a, self.robot.joints[a - 1], self.scalings[a - 1], self.axis_configs[a - 1])
                    again = mapping_problem(node)
                    if again is not None:
                        raise BusConfigError(f"{where}: {again}; the drive keeps a mapping the master did not "
                                             "configure: check what else is on the bus", a)
                    restored.append(f"{where}: {problem}: configured again")
                self.supervision.touched[a - 1] = False
        return restored

    def shutdown(self) -> None:
        """NMT pre-operational to the drives, close the log, stop the thread and bus (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self.nmt_watch.watching = False
        try:
            if self.network.bus is not None and self.configured:
                self.network.nmt.send_command(0x80)
                self.settle("the NMT pre-operational")
        except Exception:  # the bus may be gone already; shutting down must not fail
            pass
        self.simulation.co_simulate(False)
        try:
            self.network.disconnect()
        finally:
            if self.log is not None:
                self.log.close()
            self.simulation.lockstep = False   # nodes left on the bus run on wall-clock time again


class SdoSession:
    """Runs the receive thread for the duration of SDO transfers while cycles pump."""

    def __init__(self, master, axis: int):
        self.master, self.axis = master, axis

    def __enter__(self):
        master = self.master
        master.check_open()
        self.co_simulating = master.simulation.stepping
        master.simulation.co_simulate(False)
        if master.pumping:
            master.network.connect()
        return master.nodes[self.axis - 1].sdo

    def __exit__(self, *exc) -> None:
        master = self.master
        if master.pumping:
            master.network.stop_receiving()
        if self.co_simulating:
            master.simulation.co_simulate(True)
