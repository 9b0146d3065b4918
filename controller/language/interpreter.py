"""The interpreter: runs a checked program one instruction at a time.

This is the seam with the runtime (the virtual controller). The runtime owns time, motion and
I/O; the interpreter owns the program's control flow, variables, TOOL/FRAME/SPEED state and
call stack. It never blocks, sleeps or plans: each :meth:`Interpreter.next` call executes
instructions until one of them needs the outside world, and returns that as an action.

Usage::

    from controller.language import ProgramLibrary, Interpreter, IOState
    from controller.language.actions import Motion, SetOutput, WaitTime, WaitInput

    library = ProgramLibrary("programs", robot)      # finds NAME.prg in that folder (for CALL)
    program = library.load("pick_place")              # parse + check; raises ProgramErrors
    interp = Interpreter(program, robot, library)     # a program with errors never gets here

    io = IOState(inputs=(False,) * 16)
    while (action := interp.next(io)) is not None:
        interp.line            # 1-based line of the instruction that produced ``action``
        interp.stack           # [SourceRef, ...] outermost program first, current last
        if isinstance(action, Motion):     planner/runtime executes action.request
        elif isinstance(action, SetOutput): outputs[action.index - 1] = action.value
        elif isinstance(action, WaitTime):  dwell action.seconds (after motion has stopped)
        elif isinstance(action, WaitInput): poll action.satisfied(inputs) until true, or until
                                            action.timeout [s] passes: then
                                            io = IOState(inputs, timed_out=True)
        io = IOState(inputs=current_inputs)  # fresh inputs for IF/WHILE/WAIT decisions
    # None: the program has ended (interp.finished is True)

Actions (``controller.language.actions``), each with ``.source`` (a ``SourceRef``: file, line,
column, instruction text):

- ``Motion(request)``: ``request`` is a planner ``MoveJ/MoveL/MoveC/MoveS`` in SI units and world
  coordinates (the program's FRAME applied, its TOOL in ``request.tool``, SPEED already folded
  into the speeds, zones in metres). The interpreter does not wait for the move: the next call
  returns the next action, so the runtime can look ahead for blending. ``WaitTime`` and
  ``WaitInput`` mean "after the motion so far has finished".
- ``SetOutput(index, value)``: digital output DO[index] (1..16).
- ``WaitTime(seconds)``.
- ``WaitInput(condition, text, timeout)``: ``text`` is the condition as written (for the pendant).

Run / step / hold / resume: the runtime decides when to call ``next``. Stepping is one call per
instruction; holding is not calling; resuming is calling again. ``interp.line`` and
``interp.stack`` always say where the program is (the instruction that produced the last
action, or the next one to run before the first call). ``Interpreter(..., start_line=n)`` starts
at a top-level instruction (not inside a block); the VAR/TOOL/FRAME/SPEED/assignment lines above
it are executed silently first, motions and I/O above it are skipped.

Errors at run time are ``ProgramError`` with the position of the instruction:
- a runaway loop: more than ``step_limit`` instructions (default 100 000) without a motion or a
  WAIT raises "endless loop: ...";
- CALL deeper than ``max_call_depth`` (default 16) raises "CALL nesting deeper than 16 ...";
- a computed point (``OFFS``) outside the workspace, a division by zero, an I/O index out of
  range: raised when executed.
After an error the interpreter is finished; ``next`` returns None.
"""
