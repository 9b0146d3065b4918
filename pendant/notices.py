"""The pendant's toasts: one per cause, never a stack.

Under load a single cause (the enabling switch dropped, a key that repeats) produced several
toasts in a row (the controller's log, the refusal of each jog refresh, the hold), up to four
stacked over the screen. Each toast here belongs to a cause ("enabling", "jog", a refused
command, an alarm); while the toast of a cause is still on screen another of the same cause is
left out (the status bar shows the present state meanwhile).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from textual.app import App

#: Words that make a refusal or drop the enabling switch's (one toast for all of them).
_ENABLING_WORDS = ("enabling", "F9")


def cause_of(what: str, text: str) -> str:
    """The cause a refusal of ``what`` (``text``: in the pendant's words) belongs to."""
    return "enabling" if any(w in text for w in _ENABLING_WORDS) else f"refused {what}"


class Notices:
    """Shows toasts on ``app``, at most one per cause at a time."""

    def __init__(self, app: "App") -> None:
        self._app = app
        self._until: dict[str, float] = {}   # cause -> monotonic time its toast goes

    def show(self, cause: str, text: str, *, title: str = "", severity: str = "information", timeout: float = 5.0) -> bool:
        """Toast ``text`` unless a toast of ``cause`` is still shown; True if it was shown."""
        now = time.monotonic()
        if self._until.get(cause, 0.0) > now:
            return False
        self._until[cause] = now + timeout
        self._app.notify(text, title=title, severity=severity, timeout=timeout)  # type: ignore[arg-type]
        return True

    def forget(self, cause: str) -> None:
        """The cause is over (e.g. the switch is enabled again): its next toast shows at once."""
        self._until.pop(cause, None)
