"""The service side: what runs in the cabinet's service process (``controller serve``, or the
caller's): sessions, files, the checker, the interpreter and the planner.

``cabinet`` (``VirtualController``: validate, dispatch), ``cabinet_commands`` and
``teach_commands`` (the commands answered here), ``feeder`` (interpreter and planner of a run),
``planning`` (the planner in a process of its own), ``sessions`` (control, event fan-out),
``server`` (the socket server), ``cabinet_cli`` (``controller run`` / ``serve``),
``run_to_end`` and ``summary`` (a whole run, as ``controller run`` prints it).
"""
