"""Operating modes (T1, T2, AUTO) and the three-position enabling switch with its watchdog.

Mode rules (EN ISO 10218-1 in spirit, as KUKA and ABB controllers apply them):

=====  ======================================  ==================  ==========
mode   speed                                   enabling switch     jogging
=====  ======================================  ==================  ==========
T1     TCP <= 250 mm/s, joints <= 25 % of max  held for any motion allowed
T2     programmed speed (at override)          held for any motion allowed
AUTO   programmed speed (at override)          not used            forbidden
=====  ======================================  ==================  ==========

Changing mode stops motion (the controller holds a running program and stops a jog).
"""

from __future__ import annotations

import enum
import threading
from dataclasses import dataclass

from controller.errors import ModeError

#: T1 reduced speed: TCP speed cap [m/s] and joint speed cap as a fraction of each joint's maximum.
T1_TCP_SPEED = 0.250
T1_JOINT_FRACTION = 0.25

#: The pendant must refresh ``enabling: enabled`` at least this often [s].
ENABLING_WATCHDOG = 0.25


class Mode(str, enum.Enum):
    T1 = "T1"
    T2 = "T2"
    AUTO = "AUTO"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class ModeRules:
    """What a mode permits."""

    needs_enabling: bool
    may_jog: bool
    reduced_speed: bool

    @staticmethod
    def of(mode: Mode) -> "ModeRules":
        return _RULES[mode]


_RULES = {
    Mode.T1: ModeRules(needs_enabling=True, may_jog=True, reduced_speed=True),
    Mode.T2: ModeRules(needs_enabling=True, may_jog=True, reduced_speed=False),
    Mode.AUTO: ModeRules(needs_enabling=False, may_jog=False, reduced_speed=False),
}


def check_motion_allowed(mode: Mode, enabling: "EnablingState", *, jog: bool) -> None:
    """Raise :class:`ModeError` saying why motion may not start now, else return."""
    rules = ModeRules.of(mode)
    if jog and not rules.may_jog:
        raise ModeError(f"jogging is not allowed in {mode}: switch to T1 or T2 (set_mode)")
    if rules.needs_enabling and enabling != EnablingState.ENABLED:
        raise ModeError(
            f"motion in {mode} needs the enabling switch held (it is {enabling}): "
            "send enabling state=enabled and keep refreshing it"
        )


class EnablingState(str, enum.Enum):
    RELEASED = "released"
    ENABLED = "enabled"
    PANIC = "panic"

    def __str__(self) -> str:
        return self.value


class EnablingSwitch:
    """Three-position enabling switch kept alive by refreshes.

    A terminal sends no key-up events, so the pendant sets ``enabled`` and must repeat it at
    least every ``watchdog`` seconds; :meth:`poll` (called every cycle with the controller time)
    drops it to ``released`` when the refreshes stop. ``panic`` (pressed through) counts as
    released for motion and stays until the pendant sends ``released`` or ``enabled`` again.
    """

    def __init__(self, watchdog: float = ENABLING_WATCHDOG):
        self.watchdog = watchdog
        self._state = EnablingState.RELEASED
        self._last_refresh = float("-inf")
        self._lock = threading.Lock()

    @property
    def state(self) -> EnablingState:
        return self._state

    @property
    def enabled(self) -> bool:
        return self._state == EnablingState.ENABLED

    def set(self, state: EnablingState, now: float) -> None:
        with self._lock:
            self._state = state
            self._last_refresh = now

    def release(self) -> None:
        with self._lock:
            self._state = EnablingState.RELEASED

    def poll(self, now: float) -> bool:
        """Apply the watchdog at controller time ``now``; True when it just released the switch."""
        with self._lock:
            if self._state == EnablingState.ENABLED and now - self._last_refresh > self.watchdog:
                self._state = EnablingState.RELEASED
                return True
            return False
