"""The motion kernel's process: build the cell and the kernel, then cycle and serve the pipe.

The loop is the whole process: each period one :meth:`MotionKernel.cycle` (which waits for its
deadline inside the master, receiving frames meanwhile), then the commands that arrived on the
pipe, at most :data:`COMMANDS_PER_CYCLE` of them. A receiver thread reads the pipe, so the cycle
only ever takes whole messages: a batch of planned samples is larger than the pipe's buffer, and
reading it in the cyclic thread waited, mid-message, for the service process to be scheduled and
write the rest. Events leave through a sender thread with a bounded queue, so a service side
that stops reading can never block a cycle: state and frames events are dropped first (the next
snapshot supersedes them).
"""

from __future__ import annotations

import collections
import gc
import signal
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable

from controller import errors as error_types
from controller.bus.clock import CYCLIC_PRIORITY, RealtimeClock, realtime_priority
from controller.cell import build_cell
from controller.fieldbus.network import set_thread_priority
from controller.robot import RobotModel, load_robot
from controller.runtime.kernel.digital_io import VirtualIO
from controller.runtime.kernel.motion_kernel import MotionKernel
from controller.runtime.kernel.peripherals import load_cell_file

#: Kernel commands handled after one cycle at most (the rest wait for the next one).
COMMANDS_PER_CYCLE = 8
#: Commands that go ahead of every other one in the inbox (the E-stop button).
URGENT_COMMANDS = frozenset({"estop"})
#: How often the kernel publishes its statistics [s]: ``get_statistics`` is answered from that
#: copy on the service side, so that no observer's request ever reaches the cycle.
STATISTICS_PERIOD = 0.25
#: Messages read off the pipe and not yet handled, at most; beyond, the receiver stops reading,
#: so the service side's sends wait on the pipe again (backpressure, not memory).
MAX_INBOX = 256
#: Events queued for the service side at most; beyond, state and frames events are dropped.
MAX_OUTBOX = 200
#: The collector's thresholds in the kernel process (young collections only, rarely older ones).
GC_THRESHOLDS = (20_000, 50, 1_000)


@dataclass
class KernelConfig:
    """Everything the kernel process needs to build its cell (picklable)."""

    robot: Any                      # robot name or file (or a RobotModel, in-process only)
    clock: str = "lockstep"
    period: float = 0.004
    interface: str = "virtual"
    channel: str = "cell"
    alarm_log: str | None = None
    bus_log: str | None = None
    cell_file: str | None = None
    master_options: dict = field(default_factory=dict)
    drive_options: dict = field(default_factory=dict)


def build_kernel(config: KernelConfig, sink: Callable[[str, Any], None],
                 before_first_cycle: Callable[[], None] | None = None):
    """The cell and its kernel from ``config`` (in whichever process runs the kernel).

    ``before_first_cycle`` runs once the cell is booted, just before the kernel's first cycle
    starts the cycle grid (slow preparations belong there, not between two cycles)."""
    robot = config.robot if isinstance(config.robot, RobotModel) else load_robot(config.robot)
    io = VirtualIO()
    if config.cell_file is not None:
        io.attach(load_cell_file(config.cell_file))
    cell = build_cell(robot, clock=config.clock, period=config.period, interface=config.interface,
                      channel=config.channel, bus_log=config.bus_log, master_options=config.master_options,
                      drive_options=config.drive_options)
    try:
        if before_first_cycle is not None:
            before_first_cycle()
        kernel = MotionKernel(robot, cell, sink, alarm_log=config.alarm_log, io=io)
    except BaseException:
        cell.shutdown()
        raise
    return cell, kernel


class CollectorPauses:
    """The garbage collector's pauses in this process (a ``gc.callbacks`` entry): per generation
    how many collections ran and the longest one [s], for the statistics: a cycle that overran
    can be told from a collection that ran in it."""

    def __init__(self) -> None:
        self.count = [0, 0, 0]
        self.longest = [0.0, 0.0, 0.0]
        self._start: float | None = None

    def __call__(self, phase: str, info: dict) -> None:
        if phase == "start":
            self._start = time.perf_counter()
        elif self._start is not None:
            generation = min(int(info.get("generation", 2)), 2)
            self.count[generation] += 1
            self.longest[generation] = max(self.longest[generation], time.perf_counter() - self._start)
            self._start = None

    def as_dict(self) -> dict:
        return {"collections": list(self.count), "longest_ms": [round(v * 1e3, 3) for v in self.longest]}


def describe_error(exc: BaseException) -> tuple[str, str]:
    return type(exc).__name__, str(exc)


def rebuild_error(payload) -> BaseException:
    """The exception a kernel command raised, rebuilt on the service side from its name and text."""
    name, text = payload
    cls = getattr(error_types, name, None)
    if isinstance(cls, type) and issubclass(cls, error_types.ControllerError):
        try:
            return cls(text)
        except TypeError:
            pass
    return error_types.CabinetError(text)


def _die_with_parent() -> None:
    try:
        import ctypes
        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):
        pass


class _Sender:
    """The kernel process's outbox: a thread that sends, a bounded queue that never blocks."""

    def __init__(self, conn):
        self.conn = conn
        self._queue: collections.deque = collections.deque()
        self._wake = threading.Condition()
        self._stop = False
        self.dropped = 0
        self._thread = threading.Thread(target=self._run, name="kernel-sender", daemon=True)
        self._thread.start()

    def put(self, msg, droppable: bool = False) -> None:
        with self._wake:
            if droppable and len(self._queue) >= MAX_OUTBOX:
                self.dropped += 1
                return
            self._queue.append(msg)
            self._wake.notify()

    def _run(self) -> None:
        # Below the cyclic task, but above ordinary processes: a thread holding the interpreter
        # lock must never be preempted by other load while the cyclic task waits for it.
        set_thread_priority(CYCLIC_PRIORITY - 2)
        while True:
            with self._wake:
                while not self._queue and not self._stop:
                    self._wake.wait()
                if not self._queue and self._stop:
                    return
                msg = self._queue.popleft()
            try:
                self.conn.send(msg)
            except (OSError, ValueError, BrokenPipeError):
                return

    def close(self) -> None:
        with self._wake:
            self._stop = True
            self._wake.notify()
        self._thread.join(timeout=2.0)


class _Receiver:
    """The kernel process's inbox: a thread that reads whole messages off the pipe."""

    def __init__(self, conn):
        self.conn = conn
        self.messages: collections.deque = collections.deque()
        self._thread = threading.Thread(target=self._run, name="kernel-receiver", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        set_thread_priority(CYCLIC_PRIORITY - 1)   # see _Sender._run
        try:
            while True:
                while len(self.messages) >= MAX_INBOX:
                    time.sleep(0.001)
                msg = self.conn.recv()
                if msg[0] == "cmd" and msg[2] in URGENT_COMMANDS:
                    self.messages.appendleft(msg)      # ahead of everything queued
                else:
                    self.messages.append(msg)
                if msg[0] == "shutdown":
                    return
        except (EOFError, OSError):
            self.messages.append(("shutdown",))   # the service side is gone


def kernel_main(conn, config: KernelConfig) -> None:
    """Entry point of the kernel process (see the module docstring)."""

    entered = time.time()   # the wall clock: the service side compares it with its own (boot figures)
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # Ctrl-C is the service side's to handle
    sender = _Sender(conn)
    pauses = CollectorPauses()
    booted = {"entered": entered}

    def freeze_the_heap() -> None:
        # What was built so far lives as long as the process: keep it out of the collector's
        # scans, so that a full collection (tens of ms over a heap with numpy, canopen and
        # Pinocchio) never lands in a cycle; young collections stay, over the few objects a
        # cycle makes. Done before the first cycle: the cycle grid starts there.
        booted["cell"] = time.time()
        gc.collect()
        gc.freeze()
        gc.set_threshold(*GC_THRESHOLDS)
        gc.callbacks.append(pauses)

    try:
        cell, kernel = build_kernel(config, lambda kind, data: sender.put(("event", kind, data),
                                                                          droppable=kind in ("state", "frames")),
                                    before_first_cycle=freeze_the_heap)
    except BaseException as exc:   # noqa: BLE001 - said to the parent, then the process ends
        sender.put(("fatal", f"{type(exc).__name__}: {exc}"))
        sender.close()
        return
    kernel.observation.collector_pauses = pauses
    inbox = _Receiver(conn).messages
    booted["ready"] = time.time()
    sender.put(("ready", kernel.raw_state(), booted))
    every = max(1, round(STATISTICS_PERIOD / kernel.master.period))
    sender.put(("statistics", kernel.observation.get_statistics()))
    stop = False
    try:
        sys.setswitchinterval(0.0005)
        with realtime_priority() as granted:
            kernel.log("cyclic task: realtime priority (SCHED_FIFO)" if granted
                       else "cyclic task: normal priority (the OS refused SCHED_FIFO: expect more late cycles)")
            clock = cell.master.clock
            if isinstance(clock, RealtimeClock):
                clock.rebase(clock.time)   # the grid starts now: the set-up above is no late cycle
            while not stop:
                kernel.cycle()
                if kernel.master.cycle_count % every == 0:
                    sender.put(("statistics", kernel.observation.get_statistics()))
                handled = 0
                while handled < COMMANDS_PER_CYCLE and inbox:
                    msg = inbox.popleft()
                    handled += 1
                    if msg[0] == "shutdown":
                        stop = True
                        break
                    _, rid, name, args = msg
                    try:
                        data = kernel.handle(name, args)
                        ok = True
                    except error_types.ControllerError as exc:
                        data, ok = describe_error(exc), False
                    except Exception as exc:   # noqa: BLE001 - a bug answers, never kills the cycle
                        data, ok = ("CabinetError", f"{name} failed inside the motion kernel: {exc!r}; "
                                                    "this is a bug, please report it"), False
                        traceback.print_exc()
                    if rid:
                        sender.put(("reply", rid, ok, data, kernel.raw_state()))
    except BaseException as exc:   # noqa: BLE001 - the reason goes to the parent
        sender.put(("fatal", f"{type(exc).__name__}: {exc}"))
    finally:
        try:
            cell.shutdown()
        finally:
            kernel.shutdown()
            sender.close()
