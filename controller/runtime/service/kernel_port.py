"""How the service side reaches the motion kernel: in this process (lockstep) or in its own.

Both ports offer the same three things to :class:`~controller.runtime.service.cabinet.VirtualController`:
``call(name, args) -> data`` (a kernel command, raising its ControllerError), the kernel's
events handed to ``on_event(kind, data)``, and ``snapshot()`` (the latest state). The kernel
publishes its raw state (:func:`~controller.runtime.kernel.state_capture.capture_state`); the port renders
it into the snapshot (:func:`~controller.runtime.wire.snapshot.render_state`), on this side.

- :class:`LocalKernel` (lockstep): the kernel object itself; cycles run only when the caller
  advances time, commands and cycles take turns on one lock, a request for program steps is
  answered at once. Deterministic: the same run gives the same CAN log byte for byte.
- :class:`KernelProcess` (realtime): the kernel runs in a child process
  (:mod:`controller.runtime.kernel.process`) under SCHED_FIFO where granted, fed over a pipe;
  its state arrives with every state event (20 Hz) and after every command, so ``get_state``
  never waits for the kernel. Sockets, JSON, files, the checker, the interpreter and the planner
  all stay in this process: none of them can delay a cycle.
"""

from __future__ import annotations

import collections
import contextlib
import itertools
import multiprocessing
import os
import queue
import threading
import time
from typing import Any, Callable

from controller.errors import CabinetError, ControllerError
from controller.runtime.kernel.process import KernelConfig, build_kernel, kernel_main, rebuild_error
from controller.runtime.service.urgency import make_urgent
from controller.runtime.wire.snapshot import render_state

#: How long a kernel command may take before the call gives up [s] (enable runs bus cycles).
CALL_TIMEOUT = 10.0
#: How long the kernel process may take to start (imports, boot of the drives) [s].
START_TIMEOUT = 60.0
#: Kernel events waiting to go to the sessions beyond which ``frames`` events are dropped.
MAX_PENDING_EVENTS = 1000
#: Thread-pool sizes of the BLAS libraries, set to 1 for the kernel process.
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


class LocalKernel:
    """The kernel in this process, advanced by the caller (lockstep)."""

    def __init__(self, config: KernelConfig, on_event: Callable[[str, Any], None]):
        self._on_event = on_event
        self._lock = threading.RLock()
        self.cell, self.kernel = build_kernel(config, self._sink)
        self.loop_error: BaseException | None = None
        self.boot_seconds: dict[str, float] = {}   # (the kernel process's start phases: none here)

    def _sink(self, kind: str, data: Any) -> None:
        if kind == "state":
            data = render_state(data, self.kernel.robot)
        self._on_event(kind, data)

    @property
    def time(self) -> float:
        return self.kernel.time

    def call(self, name: str, args: dict | None = None) -> Any:
        with self._lock:
            return self.kernel.handle(name, args or {})

    def send(self, name: str, args: dict | None = None) -> None:
        """A kernel command whose reply nobody waits for (here: run at once)."""
        self.call(name, args)

    def cycle(self) -> None:
        with self._lock:
            self.kernel.cycle()

    def statistics(self) -> dict:
        """The kernel's statistics (lockstep: computed now, between two cycles)."""
        return self.call("get_statistics")

    def snapshot(self) -> dict:
        with self._lock:
            return render_state(self.kernel.raw_state(), self.kernel.robot)

    def shutdown(self) -> None:
        try:
            self.cell.shutdown()
        finally:
            self.kernel.shutdown()


@contextlib.contextmanager
def _single_threaded_blas():
    """Spawn with one BLAS thread (numpy's and scipy's OpenBLAS each start a pool otherwise): the
    kernel's arrays are tiny, and a pool's threads run at normal priority, so a cycle that ever
    handed them work could wait behind any other process on the machine."""
    saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARIABLES}
    os.environ.update({k: "1" for k in BLAS_THREAD_VARIABLES})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class EventPublisher:
    """The kernel's events handed on to the sessions from a thread of its own.

    The port's reader only queues them (a state as a marker: the latest one is rendered when it
    goes out, so states waiting together go out once), and goes straight on to the next
    message: an E-stop's reply behind a state event no longer waits while that state is
    rendered and fanned out to 60 connections (each delivery takes a lock of its connection, so
    one preempted observer thread held the reply up by tens of ms). Beyond ``limit`` waiting
    events, ``frames`` events are dropped (a slow fan-out never grows the process); the others
    come at the kernel's own pace and are never dropped (a run's ``need_steps`` among them).
    It runs at the ordinary priority, and so do the threads its handlers start (the run feeder's).
    """

    def __init__(self, deliver: Callable[[str, Any], None], limit: int = MAX_PENDING_EVENTS):
        self._deliver = deliver
        self._limit = limit
        self._events: collections.deque = collections.deque()
        self._wake = threading.Condition()
        self._closed = False
        self.last_error: str | None = None
        self._thread = threading.Thread(target=self._run, name="kernel-events", daemon=True)
        self._thread.start()

    def put(self, kind: str, data: Any = None) -> None:
        with self._wake:
            if kind == "state" and self._events and self._events[-1][0] == "state":
                return                                   # the one waiting goes out as the latest
            if kind == "frames" and len(self._events) >= self._limit:
                return
            self._events.append((kind, data))
            self._wake.notify()

    def _run(self) -> None:
        while True:
            with self._wake:
                while not self._events and not self._closed:
                    self._wake.wait()
                if self._closed:
                    return
                kind, data = self._events.popleft()
            try:
                self._deliver(kind, data)
            except Exception as exc:   # noqa: BLE001 - a bug in one handler never stops the events
                self.last_error = f"{kind} event: {exc!r}"

    def close(self) -> None:
        with self._wake:
            self._closed = True
            self._wake.notify()
        self._thread.join(timeout=2.0)


class KernelProcess:
    """The kernel in a child process (realtime); see the module docstring."""

    def __init__(self, config: KernelConfig, on_event: Callable[[str, Any], None], robot):
        self._on_event = on_event
        self._events = EventPublisher(self._publish)
        self._robot = robot        # the model the kernel's raw state is rendered with
        self._raw: dict | None = None
        self._statistics: dict = {}
        self._rendered: tuple[dict | None, dict] = (None, {})   # (raw, its snapshot)
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe(duplex=True)
        self._send_lock = threading.Lock()
        self._ids = itertools.count(1)
        self._pending: dict[int, queue.Queue] = {}
        self._pending_lock = threading.Lock()
        self._ready = threading.Event()
        self._closed = False
        self.loop_error: BaseException | None = None
        #: How long the start took [s], by phase (the kernel process's own wall-clock stamps)
        self.boot_seconds: dict[str, float] = {}
        self._spawned = time.time()
        self.process = ctx.Process(target=kernel_main, args=(child, config), name="motion-kernel", daemon=True)
        with _single_threaded_blas():
            self.process.start()
        child.close()
        self._reader = threading.Thread(target=self._read, name="kernel-reader", daemon=True)
        self._reader.start()
        if not self._ready.wait(START_TIMEOUT) or self.loop_error is not None:
            self.shutdown()
            raise ControllerError(f"the motion kernel did not start: {self.loop_error or 'no answer'}")

    @property
    def time(self) -> float:
        raw = self._raw
        return float(raw["time"]) if raw else 0.0

    def snapshot(self) -> dict:
        """The latest state, rendered once per state the kernel sent (on first demand)."""
        raw = self._raw
        done_for, snap = self._rendered
        if raw is None or done_for is raw:
            return snap
        snap = render_state(raw, self._robot)
        self._rendered = (raw, snap)
        return snap

    def statistics(self) -> dict:
        """The statistics the kernel published last (every ``STATISTICS_PERIOD``): reading
        them costs the cycle nothing, however many ask. The same dict until the next
        publication (so a reply to it is encoded once, not per request): read it, never change it."""
        return self._statistics

    def _read(self) -> None:
        make_urgent(None, True)        # the kernel's replies (an E-stop's) ahead of other load
        try:
            while True:
                msg = self._conn.recv()
                kind = msg[0]
                if kind == "event":
                    if msg[1] == "state":
                        self._raw = msg[2]
                        self._events.put("state")
                    else:
                        self._events.put(msg[1], msg[2])
                elif kind == "reply":
                    _, rid, ok, payload, raw = msg
                    self._raw = raw
                    with self._pending_lock:
                        box = self._pending.pop(rid, None)
                    if box is not None:
                        box.put((ok, payload))
                elif kind == "statistics":
                    self._statistics = msg[1]
                elif kind == "ready":
                    self._raw = msg[1]
                    self.boot_seconds = _phases(self._spawned, msg[2])
                    self._ready.set()
                elif kind == "fatal":
                    self.loop_error = ControllerError(f"the motion kernel stopped: {msg[1]}")
                    self._ready.set()
        except (EOFError, OSError):
            if not self._closed and self.loop_error is None:
                self.loop_error = ControllerError("the motion kernel process ended")
        finally:
            self._ready.set()
            with self._pending_lock:
                pending, self._pending = self._pending, {}
            for box in pending.values():
                box.put((False, ("CabinetError", "the motion kernel is not running")))

    def _publish(self, kind: str, data: Any) -> None:
        """(The publisher's thread) one event to the sessions; a state is the latest one."""
        self._on_event(kind, self.snapshot() if kind == "state" else data)

    def send(self, name: str, args: dict | None = None) -> None:
        """A kernel command whose reply nobody waits for (feeding a run)."""
        self._send(("cmd", 0, name, args or {}))

    def _send(self, msg) -> None:
        with self._send_lock:
            try:
                self._conn.send(msg)
            except (OSError, ValueError) as exc:
                raise CabinetError(f"the motion kernel is not running ({exc})") from None

    def call(self, name: str, args: dict | None = None, timeout: float = CALL_TIMEOUT) -> Any:
        if self.loop_error is not None:
            raise CabinetError(str(self.loop_error))
        rid = next(self._ids)
        box: queue.Queue = queue.Queue(maxsize=1)
        with self._pending_lock:
            self._pending[rid] = box
        self._send(("cmd", rid, name, args or {}))
        try:
            ok, payload = box.get(timeout=timeout)
        except queue.Empty:
            with self._pending_lock:
                self._pending.pop(rid, None)
            raise CabinetError(f"{name}: the motion kernel did not answer within {timeout:g} s") from None
        if ok:
            return payload
        raise rebuild_error(payload)

    def shutdown(self) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            self._send(("shutdown",))
        except CabinetError:
            pass
        self.process.join(timeout=5.0)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(timeout=2.0)
        try:
            self._conn.close()
        except OSError:
            pass
        self._reader.join(timeout=2.0)
        self._events.close()


def _phases(spawned: float, stamps: dict[str, float]) -> dict[str, float]:
    """The kernel process's start by phase [s] from its wall-clock ``stamps`` (same host)."""
    return {"kernel process and its imports": stamps["entered"] - spawned,
            "drives boot and commissioning": stamps["cell"] - stamps["entered"],
            "kernel build": stamps["ready"] - stamps["cell"]}


def wait_for(predicate: Callable[[], bool], timeout: float, error: Callable[[], BaseException | None]) -> bool:
    """Wait (wall clock) until ``predicate()``; raises what ``error()`` returns once it is set."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        exc = error()
        if exc is not None:
            raise exc
        time.sleep(0.002)
    return bool(predicate())
