"""``controller drives`` in a process of its own, serving its bus over loopback: for a test of a
master that must not share the drives' process (another interpreter, another language).

```python
import canopen
from controller.canbridge.process import DrivesProcess
with DrivesProcess("--parameter-dir", str(tmp_path)) as drives:
    network = canopen.Network()
    network.connect(**drives.bus_options())    # interface="socketcand", host, port, channel
    node = canopen.BaseNode402(1, drives.eds)
    ...
```

The process is started with ``--socketcand 0`` (a free port) and is waited for until it prints
the line of :func:`~controller.canbridge.cli.served_line`, at most ``timeout`` seconds; its
output is read all along (so that it never blocks on a full pipe) and the last lines kept for
error messages. :meth:`DrivesProcess.shutdown` (idempotent) stops it with Ctrl-C, as a user
would, and kills it if it does not end within a few seconds.
"""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import threading
from collections import deque

from controller.errors import BusTimeoutError

_SERVED = re.compile(r"socketcand: bus '([^']+)' served on (\S+) port (\d+);")
_EDS = re.compile(r"EDS: (.+?); Ctrl-C stops")
#: [s] how long the process may take to end after Ctrl-C, then after SIGTERM, before SIGKILL
STOP_GRACE = (5.0, 2.0)


class DrivesProcess:
    """``python -m controller drives --socketcand 0 ARGS...`` until :meth:`shutdown`.

    Parameters
    ----------
    *args : str
        More options of ``controller drives`` (``--nodes``, ``--parameter-dir``, ``--robot``...).
    timeout : float
        At most this long to wait for the drives to serve their bus [s].
    env, cwd :
        For :class:`subprocess.Popen` (default: this process's).
    """

    def __init__(self, *args: str, timeout: float = 60.0, env=None, cwd=None):
        command = [sys.executable, "-m", "controller", "drives", "--socketcand", "0", *args]
        self.lines: deque[str] = deque(maxlen=200)
        self._ready = threading.Event()
        self._closed = False
        self.host = self.channel = self.eds = None
        self.port = 0
        self.process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                        stderr=subprocess.STDOUT, text=True, bufsize=1, env=env, cwd=cwd)
        self._reader = threading.Thread(target=self._read, name=f"canbridge-process-{self.process.pid}",
                                        daemon=True)
        self._reader.start()
        try:
            if not self._ready.wait(timeout) or self.port == 0:
                self._reader.join(timeout=0.1)          # (the output ended: so does the process)
                try:
                    code = self.process.wait(2.0) if not self._reader.is_alive() else None
                except subprocess.TimeoutExpired:
                    code = None
                what = (f"did not serve its bus within {timeout:g} s" if code is None
                        else f"ended (exit code {code}) before serving its bus")
                raise BusTimeoutError(f"controller drives {what}; its output:\n" + self.output())
        except BaseException:
            self.shutdown()
            raise

    def _read(self) -> None:
        for line in self.process.stdout:
            line = line.rstrip("\n")
            self.lines.append(line)
            if self.eds is None and (m := _EDS.search(line)):
                self.eds = m.group(1)
            if not self._ready.is_set() and (m := _SERVED.search(line)):
                self.channel, self.host, self.port = m.group(1), m.group(2), int(m.group(3))
                self._ready.set()
        self._ready.set()        # (it ended: whoever waits learns it at once)

    def output(self) -> str:
        """The last lines the process printed."""
        return "\n".join(self.lines)

    def bus_options(self) -> dict:
        """python-can's (and ``canopen.Network.connect``'s) keywords for the served bus."""
        return {"interface": "socketcand", "host": self.host, "port": self.port, "channel": self.channel}

    def shutdown(self) -> int | None:
        """Stop the process (Ctrl-C, then SIGTERM, then SIGKILL); returns its exit code (idempotent)."""
        if not self._closed:
            self._closed = True
            process = self.process
            for stop, grace in ((lambda: process.send_signal(signal.SIGINT), STOP_GRACE[0]),
                                (process.terminate, STOP_GRACE[1]), (process.kill, None)):
                if process.poll() is not None:
                    break
                stop()
                try:
                    process.wait(grace)
                except subprocess.TimeoutExpired:
                    continue
            process.wait()
            self._reader.join(timeout=2.0)
            process.stdout.close()
        return self.process.returncode

    def __enter__(self) -> "DrivesProcess":
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown()
