"""The service side: what runs in the cabinet's service process (``controller serve``, or the
caller's): sessions, files, the checker, the interpreter and the planner.

``cabinet`` (``VirtualController``: validate, dispatch; control and state), ``program_desk``
(the program files and the loaded program), ``teach_desk`` (teaching, jogging with named tools),
``run_control`` and ``feeder`` (a run's interpreter and planner), ``planning`` (the planner in a
process of its own; ``planner_boot`` that process's first step), ``kernel_port`` (the kernel
here, or in its own process behind a pipe),
``sessions`` (control, event fan-out), ``server`` (the socket server), ``cabinet_cli``
(``controller run`` / ``serve``), ``run_to_end`` and ``summary`` (a whole run, as
``controller run`` prints it).
"""
