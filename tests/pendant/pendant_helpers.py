"""Helpers for the pendant tests: bounded waiting, what a widget shows."""

from __future__ import annotations

import itertools
import os
import time
from pathlib import Path
from typing import Callable

from rich.console import Console

REPO = Path(__file__).resolve().parents[2]
_channels = itertools.count()


def unique_channel() -> str:
    return f"pendant-test-{os.getpid()}-{next(_channels)}"


def make_controller(programs_dir: Path, clock: str, drive_options: dict | None = None):
    """The in-process controller; ``drive_options`` for its emulated drives, e.g.
    ``{"plant": "dynamics"}`` for the arm's rigid-body dynamics with holding brakes (None: the
    inertia-only plant the pendant's tests were written against, pinned now that the cabinet's
    default is the dynamics plant)."""
    from pendant.processes import virtual_controller_class

    VirtualController = virtual_controller_class()
    drive_options = {"plant": "inertia"} if drive_options is None else drive_options

    return VirtualController(robot="sr4c", programs_dir=programs_dir, clock=clock, channel=unique_channel(),
                             drive_options=drive_options)


async def wait_for(pilot, predicate: Callable[[], bool], what: str, timeout: float = 20.0) -> None:
    """Let the app run until ``predicate()`` holds (bounded: fails saying what never happened)."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            app = pilot.app
            notes = [n.message for n in getattr(app, "_notifications", [])]
            raise AssertionError(f"timed out after {timeout:g} s waiting for: {what}; the app shows {app.snapshot}; notifications: {notes}")
        await pilot.pause(0.05)


def visible_text(widget) -> str:
    """What a Static-like widget shows, as plain text at its width."""
    console = Console(width=max(widget.size.width, 40), record=True, color_system=None, file=open(os.devnull, "w"))
    content = getattr(widget, "content", None)
    console.print(content if content is not None else widget.render())
    return console.export_text()


async def press(pilot, *keys: str, gap: float = 0.02) -> None:
    """Type keys as a terminal sends them, ``gap`` seconds apart.

    ``Pilot.press`` waits for the process to go idle after every key, which never happens while
    the in-process controller runs (it then waits its 1 s maximum, twice per key); this sends
    the same key events and lets the app handle each one before the next.
    """
    import unicodedata

    from textual import events
    from textual.keys import REPLACED_KEYS, _character_to_key, _get_unicode_name_from_key

    app = pilot.app
    for key in keys:
        if len(key) == 1 and not key.isalnum():
            key = _character_to_key(key)
        original = REPLACED_KEYS.get(key, key)
        try:
            char = unicodedata.lookup(_get_unicode_name_from_key(original))
        except KeyError:
            char = key if len(key) == 1 else None
        event = events.Key(key, char)
        event.set_sender(app)
        app._driver.send_message(event)
        await pilot.pause(gap)
        await pilot._wait_for_screen()


async def palette(pilot, text: str) -> None:
    """Run a command-palette entry as a user does: Ctrl+P, type, wait for it on top, Enter."""
    from textual.command import CommandList

    await press(pilot, "ctrl+p")
    await press(pilot, *text, gap=0.01)

    def on_top() -> bool:
        try:
            results = pilot.app.screen.query_one(CommandList)
        except Exception:
            return False
        if not results.option_count:
            return False
        first = results.get_option_at_index(results.highlighted or 0)
        return text.lower() in str(first.prompt).lower()

    await wait_for(pilot, on_top, f"{text!r} on top of the command palette")
    await press(pilot, "enter")
