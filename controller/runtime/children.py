"""Children of the cabinet die with it: the planner process, and through it the resource tracker.

``kill -9`` of ``controller serve`` runs no clean-up, so a child must notice by itself that its
parent is gone (issue 25, item 9: the planner process and multiprocessing's resource tracker
stayed, about 118 MB each). The kernel process asks the OS for a signal (``PR_SET_PDEATHSIG``),
which is tied to the thread that started it; a pool's worker may be started from any thread, so
:func:`exit_with_parent` watches the parent's pid instead. The resource tracker ends by itself
once every process holding its pipe (the parent and these children) has ended.
"""

from __future__ import annotations

import os
import threading

#: How often a child looks whether its parent is still there [s].
PARENT_POLL = 0.5


def exit_with_parent(parent_pid: int, poll: float = PARENT_POLL) -> threading.Thread:
    """Start a daemon thread that ends this process (exit status 1, no clean-up: there is
    nobody left to report to) as soon as ``parent_pid`` is no longer its parent."""

    def watch() -> None:
        stop = threading.Event()
        while not stop.wait(poll):
            if os.getppid() != parent_pid:
                os._exit(1)

    thread = threading.Thread(target=watch, name="exit-with-parent", daemon=True)
    thread.start()
    return thread
