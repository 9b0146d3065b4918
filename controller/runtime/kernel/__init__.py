"""The kernel side: what runs in the motion kernel's process (its own realtime process, or the
caller's on the lockstep clock), cycle after cycle.

``process`` (the process: build the cell and the kernel, cycle, serve the pipe),
``motion_kernel`` (``MotionKernel.cycle``), ``supervisor`` (the one owner of the setpoint),
``safety`` (alarms, E-stop, watchdogs, limits), ``motion_commands`` and ``program_commands``
(the commands it runs between two cycles), ``run_state`` (a program run's steps and its
``RunState``), ``executor`` and ``ramp`` (time-scaled execution), ``jog``, ``collision``,
``states`` (the cabinet's state machine), ``operating_modes`` (T1/T2/AUTO, the enabling switch),
``digital_io`` and ``peripherals`` (the simulated cell), ``alarm_list``, ``recorder``.
Nothing here parses, plans or reads program files.
"""
