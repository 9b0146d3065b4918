"""The simulated side of a bus, as a master sees it: nodes it may step in its own thread.

Whoever simulates the other end of a bus (the emulated drives make one for themselves) owns a
:class:`BusSimulation`; the cell's composition root hands it to the master. The master learns
only this from it: the bus's fault injector, whether bus time is simulated (lockstep), the frame
counters of both sides, and :meth:`BusSimulation.step`, which lets every simulated node handle
what waits for it on the bus. It never learns what the nodes are.

In lockstep a cycle is done when the counters balance (:meth:`BusSimulation.settled`): the
simulated nodes handled every frame the master sent and the master received every frame they
sent. No wall-clock time is involved, so a run's frames and their simulated timestamps are the
same every time. In realtime the master still steps the nodes in its cyclic thread
(co-simulation: no thread hand-over per frame); they keep a thread of their own for their
timers (heartbeats, the SYNC watchdog) and for SDO sessions.
"""

from __future__ import annotations

import threading
import time
from typing import Protocol

from controller.fieldbus.faults import FaultInjector

#: The nodes' CPU is read on every 7th step and counted seven times: a thread's CPU clock is a
#: system call, two a step cost more than some nodes' work; odd, so that a cycle's first and
#: second steps (the SYNC, then the settling) take turns being sampled
CPU_SAMPLE_EVERY = 7


class SimulatedNodes(Protocol):
    """Nodes that can hand their reception to the master's thread."""

    def co_simulate(self, on: bool) -> None:
        """Stop (True) or restart (False) receiving in a thread of their own."""

    def pump(self) -> int:
        """Handle the frames waiting for them; returns how many."""


class BusSimulation:
    """The simulated nodes of one bus, their fault injector and the lockstep frame counters.

    Parameters
    ----------
    faults : FaultInjector, optional
        The bus's injector (frames dropped, delayed, drives silenced or faulted); a new one by
        default.
    """

    def __init__(self, faults: FaultInjector | None = None):
        self.faults = faults if faults is not None else FaultInjector()
        #: Bus time is simulated: frames are stamped by frame duration, not the wall clock
        self.lockstep = False
        #: [s] the cycle period, for frames the injector delays by whole periods
        self.period = 0.004
        self.master_tx = self.master_rx = self.drive_rx = self.drive_tx = 0
        self.waiting = False
        self.event = threading.Event()
        #: CPU time the simulated nodes took in the thread that steps them [s] (sampled:
        #: :data:`CPU_SAMPLE_EVERY`)
        self.cpu_seconds = 0.0
        self._steps = 0
        self._members: list[SimulatedNodes] = []
        self._stepping = False

    # --- membership --------------------------------------------------------------------------

    def join(self, nodes: SimulatedNodes) -> None:
        if nodes not in self._members:
            self._members.append(nodes)

    def leave(self, nodes: SimulatedNodes) -> None:
        if nodes in self._members:
            self._members.remove(nodes)

    @property
    def has_nodes(self) -> bool:
        """Some simulated node is on the bus (in lockstep, a cycle waits for them)."""
        return bool(self._members)

    # --- stepping ----------------------------------------------------------------------------

    @property
    def stepping(self) -> bool:
        """The master's thread handles the nodes' reception (:meth:`co_simulate`)."""
        return self._stepping and bool(self._members)

    def co_simulate(self, on: bool) -> None:
        """Hand the nodes' reception to the caller's thread (:meth:`step`), or give it back."""
        if on == self._stepping:
            return
        self._stepping = on
        for nodes in list(self._members):
            nodes.co_simulate(on)

    def step(self) -> int:
        """Let every simulated node handle what waits for it; returns how many frames."""
        if not self._stepping or not self._members:
            return 0
        self._steps += 1
        timed = self._steps % CPU_SAMPLE_EVERY == 0
        t0 = time.thread_time() if timed else 0.0
        moved = 0
        for nodes in self._members:
            moved += nodes.pump()
        if timed:
            self.cpu_seconds += (time.thread_time() - t0) * CPU_SAMPLE_EVERY
        return moved

    def settle(self, pump_own, timeout: float) -> bool:
        """Step the nodes, then ``pump_own()`` (the master's reception: frames handled), until
        :meth:`settled` (True) or, with no frame moving, ``timeout`` wall-clock seconds (False:
        frames of a third sender, or nodes going away)."""
        deadline = None
        while not self.settled():
            if self.step() + pump_own() == 0:
                deadline = deadline or time.monotonic() + timeout
                if time.monotonic() > deadline:
                    return False
                time.sleep(0.0001)
        return True

    # --- the lockstep counters -----------------------------------------------------------------

    def reset_counts(self) -> None:
        """Count from now (what was sent before the master's bus existed never reaches it)."""
        self.master_tx = self.master_rx = self.drive_tx = self.drive_rx = 0

    def settled(self) -> bool:
        """The nodes processed every frame the master sent, the master got all they sent."""
        return self.drive_rx >= self.master_tx and self.master_rx >= self.drive_tx

    def poke(self) -> None:
        if self.waiting and self.settled():
            self.event.set()

    def wait_settled(self, timeout: float) -> bool:
        """Block until :meth:`settled` (True) or ``timeout`` wall-clock seconds (False)."""
        self.event.clear()
        self.waiting = True
        try:
            if self.settled():
                return True
            return self.event.wait(timeout) or self.settled()
        finally:
            self.waiting = False
