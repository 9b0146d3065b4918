"""The cabinet's state machine: which state follows which, and a log line for every change.

::

    booting → servo_off ⇄ idle ⇄ jogging
                          idle → running ⇄ held → idle      (program end, stop)
                     servo_off ⇄ held ⇄ jogging              (servo off/on keeps a held program;
                                                             a jog from it leaves it off its path)
    any state → fault, any state → estop; fault/estop → servo_off only through ``reset``

The machine only decides *whether* a change is allowed and records it; what a change does to the
drives and the program is the controller's business (``controller.py``).
"""

from __future__ import annotations

import enum
import threading
from dataclasses import dataclass
from typing import Callable

from controller.errors import TransitionError


class State(str, enum.Enum):
    """Top-level state of the cabinet (the ``state`` field of every snapshot)."""

    BOOTING = "booting"
    SERVO_OFF = "servo_off"
    IDLE = "idle"
    JOGGING = "jogging"
    RUNNING = "running"
    HELD = "held"
    FAULT = "fault"
    ESTOP = "estop"

    def __str__(self) -> str:
        return self.value


#: Allowed ordinary transitions (FAULT and ESTOP are reachable from everywhere, see below).
TRANSITIONS: dict[State, frozenset[State]] = {
    State.BOOTING: frozenset({State.SERVO_OFF}),
    State.SERVO_OFF: frozenset({State.IDLE, State.HELD}),
    State.IDLE: frozenset({State.SERVO_OFF, State.JOGGING, State.RUNNING}),
    State.JOGGING: frozenset({State.IDLE, State.HELD}),
    State.RUNNING: frozenset({State.HELD, State.IDLE}),
    State.HELD: frozenset({State.RUNNING, State.IDLE, State.SERVO_OFF, State.JOGGING}),
    # leaving FAULT or ESTOP is a reset: the drives come back disabled.
    State.FAULT: frozenset({State.SERVO_OFF}),
    State.ESTOP: frozenset({State.SERVO_OFF}),
}

#: States in which the robot may be moving under the controller's command.
MOTION_STATES = frozenset({State.JOGGING, State.RUNNING})


@dataclass(frozen=True)
class Transition:
    """One logged change: controller time [s], from, to, and why."""

    time: float
    source: State
    target: State
    reason: str

    def text(self) -> str:
        return f"{self.source} -> {self.target}: {self.reason}"


_HINTS = {
    State.FAULT: "clear the fault with reset",
    State.ESTOP: "release the E-stop, then reset",
    State.SERVO_OFF: "switch the servos on first (servo_on)",
    State.BOOTING: "wait for the controller to finish booting",
    State.RUNNING: "hold or stop the program first",
    State.JOGGING: "stop jogging first (jog_stop)",
    State.HELD: "continue or stop the held program first",
}


class StateMachine:
    """Thread-safe current state with validated, logged transitions.

    Parameters
    ----------
    clock : callable returning the controller time [s] stamped on each transition.
    on_transition : called with each :class:`Transition` after it happened (outside the lock).
    history : how many transitions to keep in :attr:`log`.
    """

    def __init__(self, clock: Callable[[], float],
                 on_transition: Callable[[Transition], None] | None = None, history: int = 1000):
        self._clock = clock
        self._on_transition = on_transition
        self._state = State.BOOTING
        self._lock = threading.RLock()
        self._history = history
        self.log: list[Transition] = []

    @property
    def state(self) -> State:
        return self._state

    def can(self, target: State) -> bool:
        """Whether ``target`` may follow the current state."""
        return self.allowed(self._state, target)

    @staticmethod
    def allowed(source: State, target: State) -> bool:
        if target in (State.FAULT, State.ESTOP):
            # E-stop overrides a fault (and a second E-stop press is not a change);
            # a fault during E-stop is recorded as an alarm only.
            return source != target and not (source == State.ESTOP and target == State.FAULT)
        return target in TRANSITIONS[source]

    def go(self, target: State, reason: str) -> Transition:
        """Change to ``target``; raises :class:`TransitionError` if that is not allowed."""
        with self._lock:
            source = self._state
            if not self.allowed(source, target):
                hint = _HINTS.get(source, "")
                raise TransitionError(
                    f"cannot go from {source} to {target} ({reason})" + (f": {hint}" if hint else "")
                )
            self._state = target
            tr = Transition(self._clock(), source, target, reason)
            self.log.append(tr)
            del self.log[: -self._history]
        if self._on_transition is not None:
            self._on_transition(tr)
        return tr

    def require(self, *states: State, action: str) -> None:
        """Raise :class:`TransitionError` unless the current state is one of ``states``."""
        current = self._state
        if current not in states:
            hint = _HINTS.get(current, "")
            wanted = " or ".join(str(s) for s in states)
            raise TransitionError(
                f"{action} needs state {wanted}, the controller is {current}" + (f": {hint}" if hint else "")
            )
