"""The planning process's first step, before it loads the planner's modules.

This module is light on purpose (the standard library only): the pool's worker imports it to
run :func:`boot`, and everything heavy (numpy, scipy, Pinocchio, the planner) loads inside it.
The cabinet starts the planner's process once the kernel is ready, while the first sessions
come (the pendant reconnecting and taking control after a restart). A cabinet granted a better
scheduling priority than the default (``nice -10``: root or CAP_SYS_NICE) gives it to its
children; loading modules at that priority, the planner's process took a core from the pendant
for a second or two while it took control. So it loads at the default priority and takes the
cabinet's back once loaded, to plan a run's motions ahead of other load as before.
"""

from __future__ import annotations

import os
import signal
import time

#: The default scheduling priority (nice value) the planner's process loads its modules at.
LOADING_NICE = 0


def _set_nice(value: int) -> bool:
    try:
        os.setpriority(os.PRIO_PROCESS, 0, value)
    except (OSError, AttributeError):
        return False
    return True


def boot(robot_source: str, period: float, parent_pid: int) -> None:
    """The pool's initializer: watch the parent, then load the planner below the sessions'
    priority (only when the process can take its own priority back afterwards)."""
    from controller.runtime.children import exit_with_parent

    began = time.time()
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # Ctrl-C is the cabinet's (it started us with it blocked)
    exit_with_parent(parent_pid)
    own = os.getpriority(os.PRIO_PROCESS, 0) if hasattr(os, "getpriority") else LOADING_NICE
    lowered = own < LOADING_NICE and _set_nice(LOADING_NICE)
    try:
        from controller.runtime.service.planner_worker import load_planner

        load_planner(robot_source, period, began)
    finally:
        if lowered:
            _set_nice(own)
