"""Where the controller lives: a cabinet subprocess the pendant starts, a running one it
attaches to, or (for tests and debugging) one in this process."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any, Callable

from pendant.connection import Connection

STARTUP_TIMEOUT = 30.0  # s for a cabinet process to boot and accept connections
READY_POLL = 0.02  # s between two tries to connect to a booting cabinet (a refused connect costs ~nothing)
MAX_RESTARTS, RESTART_WINDOW = 3, 120.0  # at most this many restarts of an own cabinet within this many s


class PendantStartError(Exception):
    """The pendant could not reach or start its controller; the message says what to do."""


class PendantUsageError(PendantStartError):
    """A command line that cannot work (exit code 2, as for every command of the README)."""


def parse_address(text: str) -> tuple[str, int]:
    """``HOST:PORT`` -> (host, port), with a message naming the bad part."""
    host, sep, port = text.rpartition(":")
    if not sep or not host:
        raise PendantUsageError(f"--connect {text!r}: write HOST:PORT, e.g. 127.0.0.1:5020")
    try:
        number = int(port)
    except ValueError:
        raise PendantUsageError(f"--connect {text!r}: port {port!r} is not a number") from None
    if not 0 < number < 65536:
        raise PendantUsageError(f"--connect {text!r}: port {number} is outside 1..65535")
    return host, number


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def _client(host: str, port: int, token: str | None = None) -> Any:
    from controller.runtime.wire.client import ControllerClient

    return ControllerClient(host, port, token=token)


def attach(host: str, port: int, closers: tuple = (), token: str | None = None,
           revive: Callable[[], str | None] | None = None) -> Connection:
    """A connection to a running ``controller serve`` (``token``: the server's, off loopback)
    that reconnects by itself; ``revive`` (a cabinet the pendant started) runs before each try
    and starts the cabinet again if it ended, saying so."""
    from controller.errors import ControllerError

    try:
        client = _client(host, port, token)
    except (OSError, ControllerError) as exc:
        raise PendantStartError(
            f"cannot reach a controller at {host}:{port} ({exc}); start one with "
            f"`controller serve --host {host} --port {port}` or run `pendant` alone"
        ) from None
    def reconnect() -> tuple[Any, str | None]:
        restarted = revive() if revive is not None else None
        return _client(host, port, token), restarted

    return Connection(client, description=f"controller at {host}:{port}", closers=closers, reconnect=reconnect)


CABINET_NICE = -10  # the cyclic loop before the UI (and before other work on the machine)


def _end_with_parent() -> None:
    """In a child process, before it runs: end with the pendant that started it (Linux: a
    SIGTERM when the parent dies, even by SIGKILL)."""
    try:
        import ctypes
        import signal

        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):
        pass


def _prepare_cabinet_process() -> None:
    """In the cabinet's child process, before it runs: end with the pendant, and a better
    scheduling priority when allowed (root or CAP_SYS_NICE), as a real cabinet's cyclic task
    runs above its HMI."""
    _end_with_parent()
    try:
        os.nice(CABINET_NICE)
    except OSError:
        pass


def _ended(process: subprocess.Popen) -> bool:
    """Whether ``process`` has ended, reaped or not (``poll()`` says None while another thread
    waits for it: the watcher always does); the exit status stays for the watcher's ``wait()``."""
    if process.returncode is not None:
        return True
    try:
        return os.waitid(os.P_PID, process.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is not None
    except ChildProcessError:
        return True
    except (AttributeError, OSError):
        return False


#: A spare cabinet process: Python with the controller's modules imported (a third of a
#: cabinet's boot, seconds on a loaded machine), waiting for its command line on stdin.
SPARE = """
import json, sys
from controller.cli import main
import controller.runtime.service.cabinet, controller.runtime.service.server  # noqa: F401 (the boot's imports)
line = sys.stdin.readline()
if not line:
    sys.exit(0)      # the pendant ended without needing it
sys.stdin.close()
sys.exit(main(json.loads(line)))
"""


class Cabinet:
    """A ``controller serve`` subprocess on a free loopback port (its output goes to a log file).

    Once it accepts connections a spare process is made ready (:data:`SPARE`): when the cabinet
    dies, the spare becomes the new one at once, its imports already done.
    """

    def __init__(self, robot: str = "sr4c", programs: str | None = None, port: int | None = None, host: str = "127.0.0.1",
                 cell: list[str] | None = None) -> None:
        self.host = host
        self.port = port or free_port(host)
        self.log_path = Path(tempfile.gettempdir()) / f"pendant-cabinet-{self.port}.log"
        cmd = [sys.executable, "-m", "controller", "serve", "--host", host, "--port", str(self.port), "--robot", robot]
        if programs:
            cmd += ["--programs", programs]
        cmd += cell or []  # ["--cell", FILE] or ["--no-cell"]; default: cell.yaml beside the programs
        self._cmd = cmd
        self._spare: subprocess.Popen | None = None
        self._log = open(self.log_path, "w")
        self._lock = threading.Condition()   # notified when the watcher has started the cabinet again
        self._stopping = False
        self._restarted: str | None = None   # what the watcher did, until revive() reports it
        self._restarts: list[float] = []     # monotonic times of the restarts (a crash loop stops)
        self._watcher_done = False           # the watcher starts it no more (stopped, or a crash loop)
        self.process = self._spawn()
        threading.Thread(target=self._watch, name="pendant-cabinet-watch", daemon=True).start()

    def _spawn(self) -> subprocess.Popen:
        """The cabinet's process: the spare if one is ready (told its command line), else a new one."""
        spare, self._spare = self._spare, None
        if spare is not None and spare.poll() is None:
            try:
                spare.stdin.write((json.dumps(self._cmd[3:]) + "\n").encode())   # after [python, -m, controller]
                spare.stdin.close()
                try:   # it imported at the pendant's priority (below a booting cabinet's); now it is the cabinet
                    os.setpriority(os.PRIO_PROCESS, spare.pid, CABINET_NICE)
                except (OSError, AttributeError):
                    pass
                return spare
            except OSError:
                spare.kill()
        return subprocess.Popen(self._cmd, stdout=self._log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                env=os.environ.copy(), preexec_fn=_prepare_cabinet_process)

    @property
    def spare_pid(self) -> int | None:
        """The process id of the spare ready to take over, None while there is none."""
        spare = self._spare
        return spare.pid if spare is not None and spare.poll() is None else None

    def _make_spare(self) -> None:
        """Start the spare (after the cabinet is up: its imports never slow the boot it waits for)."""
        with self._lock:
            if self._stopping or (self._spare is not None and self._spare.poll() is None):
                return
            self._spare = subprocess.Popen([sys.executable, "-c", SPARE], stdout=self._log, stderr=subprocess.STDOUT,
                                           stdin=subprocess.PIPE, env=os.environ.copy(), preexec_fn=_end_with_parent)

    def _watch(self) -> None:
        """Start the cabinet again the moment its process ends (a crash, a kill), unless the
        pendant ends it or it keeps ending (a crash loop: its log says why)."""
        while True:
            code = self.process.wait()
            with self._lock:
                now = time.monotonic()
                self._restarts = [t for t in self._restarts if now - t < RESTART_WINDOW]
                if self._stopping or len(self._restarts) >= MAX_RESTARTS:
                    self._watcher_done = True
                    self._lock.notify_all()
                    return
                self._restarts.append(now)
                how = f"killed by signal {-code}" if code < 0 else f"exit code {code}"
                self._restarted = (f"the cabinet this pendant started had ended ({how}; its log: {self.log_path}); "
                                   "the pendant started it again")
                self._log.write(f"\n--- pendant: the cabinet ended ({how}); starting it again ---\n")
                self._log.flush()
                self.process = self._spawn()
                self._lock.notify_all()

    def revive(self) -> str | None:
        """Before a reconnect: if the cabinet was started again since the last call, wait
        until it accepts connections and say what happened; None if it kept running. A cabinet
        that has ended but is not started again yet (the watcher's thread not scheduled yet, on
        a busy machine) is waited for: a reconnect then would fail and back off for seconds."""
        with self._lock:
            self._lock.wait_for(lambda: self._restarted is not None or self._stopping or self._watcher_done
                                or not _ended(self.process), timeout=STARTUP_TIMEOUT)
            note, self._restarted = self._restarted, None
        if note is not None:
            self.wait_ready()
        return note

    def wait_ready(self, timeout: float = STARTUP_TIMEOUT) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                self._log.flush()
                tail = self.log_path.read_text(errors="replace")[-2000:]
                raise PendantStartError(f"the controller process exited with code {self.process.returncode}:\n{tail}")
            try:
                with socket.create_connection((self.host, self.port), timeout=0.5):
                    self._make_spare()   # in this thread: a thread that ends would take it along (PDEATHSIG)
                    return
            except OSError:
                time.sleep(READY_POLL)  # polling a subprocess's socket: there is no event to wait on
        self.shutdown()
        raise PendantStartError(f"the controller did not accept connections on {self.host}:{self.port} within {timeout:.0f} s; see {self.log_path}")

    def shutdown(self) -> None:
        """End the cabinet process (idempotent)."""
        with self._lock:
            self._stopping = True
            self._lock.notify_all()
            spare, self._spare = self._spare, None
        if spare is not None:
            spare.kill()   # it waits on stdin and holds nothing
            spare.wait()
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self._log.close()


def start_cabinet(robot: str = "sr4c", programs: str | None = None, cell: list[str] | None = None) -> tuple[Cabinet, Connection]:
    """Start a cabinet process and connect to it; the connection's close ends the process."""
    cabinet = Cabinet(robot=robot, programs=programs, cell=cell)
    cabinet.wait_ready()
    try:
        # its own cabinet: one that ended is started again before the pendant reconnects
        connection = attach(cabinet.host, cabinet.port, closers=(cabinet.shutdown,), revive=cabinet.revive)
    except Exception:
        cabinet.shutdown()
        raise
    return cabinet, connection


def virtual_controller_class() -> type:
    """``controller.runtime.VirtualController`` (docs/api.md)."""
    from controller.runtime import VirtualController
    return VirtualController


def in_process(robot: str = "sr4c", programs: str = "programs", cell_file: str | None = None,
               plant: str | None = None) -> Connection:
    """A controller in this process, lockstep paced to the wall clock (see pendant.embedded);
    ``plant``: the emulated drives' (None: the cell file's, else the controller's default)."""
    from pendant.embedded import PacedLockstep, TakingTurns

    VirtualController = virtual_controller_class()
    controller = VirtualController(robot=robot, programs_dir=programs, clock="lockstep", channel=f"pendant-{os.getpid()}-{time.monotonic_ns()}", cell_file=cell_file, plant=plant)
    pacer = PacedLockstep(controller)
    session = TakingTurns(controller.connect(), pacer)
    return Connection(session, description="in-process controller (paced lockstep)", closers=(pacer.stop, controller.shutdown))
