"""The kernel side: what runs in the motion kernel's process (its own realtime process, or the
caller's on the lockstep clock), cycle after cycle.

``process`` (the process: build the cell and the kernel, cycle, serve the pipe),
``motion_kernel`` (``MotionKernel.cycle``; drives, mode, switches, I/O, load, alarms),
``supervisor`` (the one owner of the setpoint, the run and the hold reason) with its
``jog_commands`` and ``program_commands``, ``safety`` (what must stop the robot: verdicts),
``observation`` (state events, frames, recorder, statistics), ``run_state`` (a program run's
steps and its ``RunState``), ``executor`` and ``ramp`` (time-scaled execution), ``jog``,
``collision``, ``states`` (the cabinet's state machine), ``operating_modes`` (T1/T2/AUTO, the
enabling switch), ``digital_io`` and ``peripherals`` (the simulated cell), ``alarm_list``,
``recorder``, ``cycle_times``, ``state_capture`` (the raw state every event carries).
Nothing here parses, plans or reads program files; nothing imports the service side.
"""
