"""The pendant's keep-alives: a terminal has no key-up events, so two switches are refreshed.

- :class:`EnablingSwitch` holds the three-position enabling switch as a toggled state and
  re-sends ``enabling(state="enabled")`` well inside the controller's 0.25 s watchdog;
- :class:`JogRepeater` re-sends a continuous ``jog`` while its key repeats, bridging the
  terminal's initial key-repeat delay, and sends ``jog_stop`` once the repeats stop.

Both run on threads of their own at a better priority than the UI where the system allows it,
so that a loaded desktop takes its CPU from the rendering first.
"""

from __future__ import annotations

import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING, Any

from pendant.messages import SwitchDropped

if TYPE_CHECKING:
    from pendant.connection import Connection

KEEPALIVE_NICE = -5  # the refresh threads' scheduling priority, above the UI's, where allowed


#: The socket client's thread that reads the controller's replies (controller.runtime.wire.client):
#: a refresh is answered only once it has read the reply, so it runs at the keep-alives' priority.
REPLY_READER = "api-client-read"


def raise_priority(native_id: int | None = None) -> None:
    """Run the calling thread (a keep-alive), or the thread ``native_id``, at a better
    priority than the rest of the pendant when the system allows it (Linux: CAP_SYS_NICE, e.g.
    root): a loaded desktop then takes its CPU from the rendering, not from the refresh that
    keeps the enabling switch held."""
    try:
        os.setpriority(os.PRIO_PROCESS, native_id or threading.get_native_id(), KEEPALIVE_NICE)
    except (OSError, AttributeError):
        pass   # an ordinary user: the thread keeps the process's priority


def raise_reply_readers() -> None:
    """The reply readers of this process's controller connections at the keep-alives'
    priority: under two CPU hogs a reader at the ordinary priority let replies wait up to 1.3 s,
    the refreshes on their way reached their limit and none went out for a second."""
    for thread in threading.enumerate():
        if thread.name == REPLY_READER and thread.native_id is not None:
            raise_priority(thread.native_id)


class EnablingSwitch:
    """The enabling switch held as a toggle, refreshed every ``REFRESH`` seconds while held.

    The refreshes go out on a fixed beat without waiting for each other's reply (up to
    ``MAX_IN_FLIGHT`` on their way): on a loaded desktop a reply took 0.15-0.4 s, and a refresh
    that waited for the one before reached the controller too seldom for its 0.25 s watchdog.
    A release waits until the refreshes on their way are answered, so that none of them can
    arrive after it and enable the switch again.
    """

    REFRESH = 0.05  # s: a UI stall of up to 0.2 s (the GIL is shared with the app) keeps it held
    MAX_IN_FLIGHT = 4

    def __init__(self, connection: "Connection") -> None:
        self._connection = connection
        self._held = False
        self._wake = threading.Event()
        self._in_flight = 0
        self._done = threading.Condition()
        self._pool = ThreadPoolExecutor(self.MAX_IN_FLIGHT, thread_name_prefix="pendant-enabling-refresh",
                                        initializer=raise_priority)
        self._thread = threading.Thread(target=self._run, name="pendant-enabling", daemon=True)

    @property
    def held(self) -> bool:
        return self._held

    def start(self) -> None:
        self._thread.start()

    def set(self, held: bool) -> None:
        self._held = held
        self._wake.set()

    def _run(self) -> None:
        conn = self._connection
        raise_priority()
        sent_release = True
        due = time.monotonic()
        while not conn.closed:
            if self._held:
                self._refresh()
                sent_release = False
            elif not sent_release:
                self._release()
                sent_release = True
            # while held on a fixed beat (a late wake-up shortens the next wait instead of adding
            # to it); released, the beat starts again at the next press
            now = time.monotonic()
            if self._held:
                due = max(due + self.REFRESH, now)
                wait = due - now
            else:
                due, wait = now, 1.0
            self._wake.wait(wait)
            self._wake.clear()
        if not sent_release:
            self._release()
        self._pool.shutdown(wait=False)

    def _refresh(self) -> None:
        with self._done:
            if self._in_flight >= self.MAX_IN_FLIGHT:
                return   # the controller is that slow: the ones on their way refresh it
            self._in_flight += 1
        self._pool.submit(self._send_refresh)

    def _send_refresh(self) -> None:
        result = None
        try:
            result = self._connection.command("enabling", state="enabled")
        finally:
            with self._done:
                self._in_flight -= 1
                self._done.notify_all()
        if result is not None and not result.ok and self._held:
            self._held = False
            self._connection.post(SwitchDropped("enabling", result.error or "refused"))

    def _release(self) -> None:
        with self._done:   # the refreshes still on their way first: none may follow the release
            self._done.wait_for(lambda: self._in_flight == 0, timeout=2.0)
        self._connection.command("enabling", state="released")


class JogRepeater:
    """Repeat a continuous ``jog`` while its key repeats; ``jog_stop`` when it stops repeating.

    A terminal sends a key once, waits its repeat delay (typically 250-600 ms), then repeats at
    20-40 Hz, and never says when the key is let go. The first press therefore holds the jog for
    ``FIRST_HOLD`` (bridging the delay), each repeat extends it by ``REPEAT_HOLD``; in between,
    the jog is refreshed every ``REFRESH`` s, inside the controller's 200 ms jog watchdog.
    """

    REFRESH = 0.05
    FIRST_HOLD = 0.55
    REPEAT_HOLD = 0.15

    def __init__(self, connection: "Connection") -> None:
        self._connection = connection
        self._lock = threading.Lock()
        self._args: dict[str, Any] | None = None
        self._deadline = 0.0
        self._wake = threading.Event()
        self._thread = threading.Thread(target=self._run, name="pendant-jog", daemon=True)

    @property
    def active(self) -> bool:
        return self._args is not None

    def start(self) -> None:
        self._thread.start()

    def press(self, **args: Any) -> None:
        """A (repeated) key press of a continuous jog key."""
        now = time.monotonic()
        with self._lock:
            if self._args == args and now < self._deadline:
                self._deadline = max(self._deadline, now + self.REPEAT_HOLD)
                return
            self._args = dict(args)
            self._deadline = now + self.FIRST_HOLD
        self._wake.set()

    def release(self) -> None:
        """Stop now (another key, or leaving the jog screen)."""
        with self._lock:
            was = self._args is not None
            self._args = None
        if was:
            self._connection.command("jog_stop")

    def _run(self) -> None:
        conn = self._connection
        raise_priority()
        while not conn.closed:
            with self._lock:
                args, deadline = self._args, self._deadline
            if args is None:
                self._wake.wait(1.0)
                self._wake.clear()
                continue
            if time.monotonic() >= deadline:
                with self._lock:
                    if self._args is args:
                        self._args = None
                conn.command("jog_stop")
                continue
            result = conn.command("jog", **args)
            if not result.ok and "still" in (result.error or ""):
                # the previous jog is still ramping down: keep offering this one until it stands
                self._wake.wait(self.REFRESH)
                self._wake.clear()
                continue
            if not result.ok:
                with self._lock:
                    if self._args is args:
                        self._args = None
                conn.post(SwitchDropped("jog", result.error or "refused"))
                continue
            self._wake.wait(self.REFRESH)
            self._wake.clear()
