"""Where planning runs: in the caller (lockstep), or in a process of its own (realtime).

Planning a long spline is tens to hundreds of milliseconds of Python. In a thread it would hold
the interpreter lock against the cyclic loop and the emulated drives' threads, and the drives
would see late SYNCs; in a separate process it runs in parallel and the loop keeps its period.
The interpreter stays in the cabinet's process (it is cheap); only ``Planner.plan`` calls travel,
as motion requests out and a Trajectory back (both plain picklable dataclasses).
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from controller.errors import PlanningError
from controller.planner import Planner
from controller.runtime.service.planner_boot import boot
from controller.runtime.service import planner_worker

class PlannerService:
    """``plan(requests, q_start, t1) -> Trajectory`` with the cabinet's planner.

    Parameters
    ----------
    planner : the in-process Planner (used directly when ``robot_source`` is None).
    robot_source : robot name or file to load in the planning process; None plans in-process.
    period : interpolation period [s].
    """

    def __init__(self, planner: Planner, robot_source: str | Path | None, period: float, start: bool = True):
        self.planner = planner
        self._source, self._period = robot_source, period
        self._pool: ProcessPoolExecutor | None = None
        self._closed = False
        self._starting = threading.Lock()   # start() comes from a timer or a session's thread
        #: How long the planning process took to start [s], by phase (after :meth:`wait_ready`)
        self.boot_seconds: dict[str, float] = {}
        if start:
            self.start()

    def start(self) -> None:
        """Start the planning process (once; none when planning in-process): :meth:`wait_ready`
        waits for it, and so does a first :meth:`plan`."""
        with self._starting:
            if self._source is None or self._pool is not None or self._closed:
                return
            self._spawned = time.time()
            # Ctrl-C reaches the whole process group and is the cabinet's alone to answer: the
            # process starts with SIGINT blocked (a signal mask is inherited; this may run in
            # any thread, where signal.signal cannot), and boot() then ignores it.
            masked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
            try:
                self._pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"), initializer=boot,
                                                 initargs=(str(self._source), self._period, os.getpid()))
                self._ready = self._pool.submit(planner_worker.ping)
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, masked)

    def wait_ready(self, timeout: float = 60.0) -> None:
        """Block until the planning process has loaded the robot (so the first run starts at once)."""
        if self._pool is not None:
            began, ready = self._ready.result(timeout=timeout)
            self.boot_seconds = {"planner process start": began - self._spawned,
                                 "planner imports and robot load": ready - began}

    @property
    def started(self) -> bool:
        """Whether :meth:`start` has nothing (more) to do."""
        return self._source is None or self._pool is not None or self._closed

    @property
    def separate(self) -> bool:
        return self._pool is not None

    def plan(self, requests, q_start, t1: bool):
        self.start()                   # (once) a plan before the cabinet started it waits for it
        if self._pool is None:
            return self.planner.plan(requests, q_start, override=1.0, t1=t1)
        result = self._pool.submit(planner_worker.plan, list(requests), q_start, t1).result()
        if result[0] == "ok":
            return result[1]
        raise PlanningError(result[1], reason=result[2])

    def shutdown(self) -> None:
        """Stop the planning process (idempotent)."""
        with self._starting:
            self._closed = True
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
