"""Helpers of the runtime tests: an operator at the pendant, path distances."""

from __future__ import annotations

import threading
import time

import numpy as np

from controller.runtime import VirtualController
from controller.runtime.kernel.states import State


MOVES = """\
PROGRAM moves
  MOVJ HOME VJ=50% FINE
  MOVL A V=300mm/s FINE
  MOVL B V=300mm/s FINE
  SET DO[2]=ON
  WAIT 0.2s
  MOVJ HOME VJ=50% FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  A = CART(385, 150, 654.378, -150, 0, -90)
  B = CART(385, -150, 554.378, -150, 0, -90)
"""

FAST = """\
PROGRAM fast
  MOVJ HOME VJ=50% FINE
  MOVL A V=1000mm/s FINE
  MOVL B V=1000mm/s FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  A = CART(385, 150, 654.378, -150, 0, -90)
  B = CART(385, -150, 554.378, -150, 0, -90)
"""

WAITS = """\
PROGRAM waits
  MOVJ HOME VJ=50% FINE
  WAIT DI[3]=ON TIMEOUT=5s
  IF TIMEDOUT THEN
    SET DO[5]=ON
  ELSE
    SET DO[4]=ON
  ENDIF
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
"""

class Operator:
    """A person at the pendant: a session with control, who keeps the enabling switch held."""

    def __init__(self, cabinet: VirtualController):
        self.c = cabinet
        self.s = cabinet.connect()
        self.hold_enabling = False
        self.ok("take_control")

    def cmd(self, name, **args):
        return self.s.command(name, **args)

    def ok(self, name, **args):
        reply = self.s.command(name, **args)
        assert reply.ok, f"{name} {args}: {reply.error}"
        return reply.data

    def enable(self):
        self.hold_enabling = True
        self.ok("enabling", state="enabled")
        self.last_refresh = self.c.time

    def release(self):
        self.hold_enabling = False
        self.ok("enabling", state="released")

    def ready(self, mode="T2", enabling=True):
        self.ok("servo_on")
        self.ok("set_mode", mode=mode)
        if enabling:
            self.enable()

    def start(self, program, seconds=0.0, mode="T2"):
        """Servo on in ``mode`` (enabling held outside AUTO), run ``program``, ``seconds`` on."""
        self.ready(mode, enabling=mode != "AUTO")
        self.ok("load_program", program=program)
        self.ok("run")
        if seconds:
            self.advance(seconds)

    def advance(self, seconds):
        self.until(lambda: False, seconds)

    def until(self, predicate, timeout):
        """Run the cabinet (refreshing the enabling switch every 0.1 s) until ``predicate``."""
        c = self.c
        end = c.time + timeout
        next_refresh = c.time
        while c.time < end - 1e-9:
            if predicate():
                return True
            if c.time >= next_refresh - 1e-9:
                if self.hold_enabling:
                    self.s.command("enabling", state="enabled")
                    self.last_refresh = c.time
                next_refresh = c.time + 0.1
            c.run_until(lambda: c.time >= min(next_refresh, end) - 1e-9 or predicate(), timeout=0.1)
        return bool(predicate())

    def state(self) -> State:
        return self.c.kernel.machine.state

    def wait_state(self, state: State, timeout=30.0):
        assert self.until(lambda: self.c.kernel.machine.state == state, timeout), \
            f"state {self.c.kernel.machine.state}, expected {state}"


def tcp_path_distance(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Distance of each point (M, k) to the polyline ``path`` (N, k)."""
    a, b = path[:-1], path[1:]
    ab = b - a
    denom = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-30)
    out = np.empty(len(points))
    for i, p in enumerate(points):
        h = np.clip(np.einsum("ij,ij->i", p - a, ab) / denom, 0.0, 1.0)
        out[i] = np.min(np.linalg.norm(a + h[:, None] * ab - p, axis=1))
    return out


class LockstepDriver:
    """Advances a lockstep cabinet from a thread by ``step`` seconds every ``pause`` of wall time
    (a third node's SDO needs the bus to run while the test thread waits for its answer)."""

    def __init__(self, op: "Operator", step: float = 0.02, pause: float = 0.001):
        self.op, self.step, self.pause = op, step, pause
        self.stop, self.error = threading.Event(), None
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        try:
            while not self.stop.is_set():
                self.op.advance(self.step)
                time.sleep(self.pause)
        except BaseException as exc:   # noqa: BLE001
            self.error = exc

    def close(self):
        self.stop.set()
        self.thread.join(10)
        assert self.error is None, self.error
