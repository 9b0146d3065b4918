"""What the pendant does when its controller goes and comes back.

An attached cabinet (``pendant --connect``) is reconnected by the connection with a growing
pause; the pendant then only watches (another pendant may have taken control meanwhile). A
cabinet the pendant started itself is started again by the connection when its process ended
(:meth:`pendant.processes.Cabinet.revive`): the pendant raises an alarm of its own saying so,
takes control again (it owns that cabinet) and offers back what the new cabinet does not know:
the program that was loaded and the payload that was set, as a vendor controller restores its
program pointer and load data after a restart.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

from pendant.messages import ConnectionLost, Reconnected
from pendant.screens.dialogs import ChoiceDialog
from pendant.snapshot import Snapshot

if TYPE_CHECKING:
    from pendant.app import PendantApp

RESTART_NOTICE_TIMEOUT = 30.0  # s the alarm's toast stays


def what_to_offer(before: Snapshot) -> list[str]:
    """The words for what a restarted cabinet lost and the pendant can give back."""
    out = []
    if before.program:
        out.append(f"load {before.program} again")
    if before.payload is not None:
        x, y, z = before.payload.cog
        out.append(f"set the payload {before.payload.mass:g} kg @ ({x:g}, {y:g}, {z:g}) mm again")
    return out


class Recovery:
    """Follows the connection's losses and returns on ``app`` (see the module docstring)."""

    def __init__(self, app: "PendantApp") -> None:
        self.app = app
        self._before = Snapshot()   # the last state shown before the connection was lost

    def lost(self, message: ConnectionLost) -> None:
        app = self.app
        if app.snapshot.connected:
            self._before = app.snapshot
        again = ": RECONNECTING by itself" if message.reconnecting else ": restart the pendant"
        app.log_event(time.time(), f"{message.reason}{again}")
        app.notify(message.reason + again, title="connection lost", severity="error", timeout=10)

    def reconnected(self, message: Reconnected) -> None:
        app = self.app
        snap = app.connection.latest()
        before = self._before
        new_boot = bool(snap.boot and before.boot and snap.boot != before.boot)   # the kernel's own word
        if snap.connected and before.connected and (new_boot or snap.time < before.time - 1.0):
            app.log_event(time.time(), f"the controller restarted (its clock began again: {snap.time:.1f} s, was {before.time:.1f} s)")
        if message.restarted:
            text = f"{message.restarted}: the program and the payload are gone from it; this pendant takes control again"
            app.log_event(time.time(), f"ALARM pendant: {text}", "alarm")
            app.notify(text, title="ALARM: cabinet restarted", severity="error", timeout=RESTART_NOTICE_TIMEOUT)
            app.operations.after_reconnect(take_control=True)
            self._offer_back(before)
        else:
            text = f"reconnected to the {message.description}: this pendant only watches; Ctrl+P → Take control to operate"
            app.log_event(time.time(), text)
            app.notify(text, title="reconnected", severity="warning", timeout=10)
            app.operations.after_reconnect()

    def _offer_back(self, before: Snapshot) -> None:
        offers = what_to_offer(before)
        if not offers:
            return

        def answered(choice: str | None) -> None:
            if choice != "restore":
                return
            if before.payload is not None:
                x, y, z = before.payload.cog
                self.app.send("set_load", mass=before.payload.mass, cx=x, cy=y, cz=z)
            if before.program:
                self.app.send("load_program", program=before.program)

        self.app.push_screen(ChoiceDialog("The cabinet was started again", "Restore what it lost: " + " and ".join(offers) + "?",
                                          [("restore", "Restore", "r"), ("leave", "Leave it", "l")]), answered)
