"""The E-stop's path through the service process runs ahead of other load on the machine.

The controlling session's E-stop crosses three threads here: its connection's reader (the
line), the kernel port's reader (the kernel's reply) and its connection's writer (the reply).
On a busy machine (observers flooding the server, other processes) each waited for a core
behind everything else, and for the interpreter lock held by a thread the OS had preempted:
the round trip went from 8-26 ms to 128-821 ms (issue 25, item 4). These threads therefore run
under ``SCHED_FIFO`` at :data:`URGENT_PRIORITY` (below every thread of the kernel process), where
the OS grants it, and the controlling session's other commands run at the ordinary priority
again (:func:`ordinary`): a long check of a big program never holds a core ahead of the
machine's other work. Every connection's writer runs so too: what it sends is bounded by the
server's own rates, and a writer preempted while holding the interpreter lock held up the
E-stop's path; no observer's reader or command ever does. ``controller serve`` also switches
threads every :data:`SWITCH_INTERVAL`.
"""

from __future__ import annotations

import contextlib
import os
import threading
from typing import Iterator

from controller.fieldbus.network import set_thread_priority

#: SCHED_FIFO priority of the E-stop's path in the service process (the kernel's threads run at
#: CYCLIC_PRIORITY - 2 = 18 and above: the cycle always comes first).
URGENT_PRIORITY = 1
#: The service process's interpreter switch interval [s]: a thread of the E-stop's path that
#: waits for the lock gets it from a busy thread (a check, a plan) within this (default 5 ms).
SWITCH_INTERVAL = 0.001


def make_urgent(native_id: int | None, on: bool) -> bool:
    """Put the thread of ``native_id`` (None: the calling one) under SCHED_FIFO at
    :data:`URGENT_PRIORITY` (``on``) or back to the ordinary policy; whether the OS agreed."""
    tid = 0 if native_id is None or native_id == threading.get_native_id() else native_id
    if on:
        return set_thread_priority(URGENT_PRIORITY, tid)
    try:
        os.sched_setscheduler(tid, os.SCHED_OTHER, os.sched_param(0))
        return True
    except (OSError, ValueError, AttributeError):
        return False


@contextlib.contextmanager
def ordinary(urgent: bool) -> Iterator[None]:
    """The calling thread at the ordinary priority inside the block, if it is ``urgent`` now
    (and urgent again after it)."""
    if not urgent:
        yield
        return
    make_urgent(None, False)
    try:
        yield
    finally:
        make_urgent(None, True)
