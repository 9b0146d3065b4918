"""The pendant's garbage collection, kept off the enabling switch's path.

Every Python thread of the pendant needs the interpreter lock, the keep-alive that refreshes the
enabling switch too. A full (generation 2) collection holds that lock for as long as it takes
to traverse every object the app keeps: under two CPU hogs that was 0.4-0.6 s, twice the
controller's 0.25 s watchdog, and the switch was released (bench_pendant.py --watchdog-seconds).
So the objects a screen is made of are frozen once it is built (out of the collector's sight:
they live as long as the app), and while the switch is held no automatic full collection runs
(the young generations are still collected: they hold the short-lived objects and take a few
ms); the deferred one runs on its own when the switch is let go.
"""

from __future__ import annotations

import gc

#: Generation-2 threshold while the switch is held: no automatic full collection.
DEFERRED = 1_000_000_000


class Collector:
    """``freeze()`` after a screen was built; ``hold(True/False)`` with the enabling switch."""

    def __init__(self) -> None:
        self._full_threshold = gc.get_threshold()[2]
        self._held = False
        self._freeze_pending = False

    def freeze(self) -> None:
        """Collect, then move every object left (the app, its screens) out of the collector's
        sight; while the switch is held this waits for its release."""
        if self._held:
            self._freeze_pending = True
            return
        self._freeze_pending = False
        gc.collect()
        gc.freeze()

    def hold(self, held: bool) -> None:
        """The enabling switch is held (no automatic full collection) or let go (as before)."""
        if held == self._held:
            return
        self._held = held
        young, middle, _ = gc.get_threshold()
        gc.set_threshold(young, middle, DEFERRED if held else self._full_threshold)
        if not held and self._freeze_pending:
            self.freeze()
