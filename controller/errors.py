"""The one exception tree of the controller.

Every error the controller raises on purpose derives from :class:`ControllerError`, so a
caller (the CLI, the runtime, the pendant) can catch one class and print ``str(err)``, which
always says *where* (file and key, point, axis, instruction) and *what to do*.
Each sub-package adds its classes here rather than in a module of its own, as python-can
keeps its whole tree in ``can.exceptions``.
"""

from __future__ import annotations


class ControllerError(Exception):
    """Base of every error the controller raises on purpose."""


# --- robot description and kinematics -----------------------------------------------------


class RobotFileError(ControllerError):
    """A robot file is missing, unreadable or invalid.

    ``problems`` lists every problem found as ``"key: reason"`` strings, so that one load
    reports all of them at once.
    """

    def __init__(self, source: str, problems: list[str]):
        self.source = source
        self.problems = list(problems)
        lines = "\n".join(f"  {p}" for p in self.problems)
        super().__init__(f"{source}: invalid robot file ({len(self.problems)} problem(s)):\n{lines}")


class KinematicsError(ControllerError):
    """Base of kinematics failures (bad input shapes are ``ValueError`` instead)."""


class IKError(KinematicsError):
    """No inverse-kinematics solution satisfies the request.

    ``reason`` is one of ``"unreachable"``, ``"joint_limit"``, ``"singular"``, ``"no_convergence"``;
    ``joint`` is the 1-based joint number when a limit is to blame.
    """

    def __init__(self, message: str, reason: str, joint: int | None = None):
        self.reason = reason
        self.joint = joint
        super().__init__(message)


# --- motion math (controller.motion) ------------------------------------------------------


class MotionError(ControllerError):
    """Base of motion-math failures: a profile or curve that cannot be built as asked."""


class ScurveInfeasibleError(MotionError):
    """No jerk-limited profile meets the request.

    ``bound`` names what is violated: ``"v0"`` or ``"v1"`` (a boundary speed above ``v_max``),
    ``"distance"`` (too short to change speed from v0 to v1 under a_max and j_max) or
    ``"duration"`` (a stretch asked for more time than the boundary speeds allow).
    ``value`` is what was asked, ``limit`` the bound it violates and ``excess = |value - limit|``,
    all in SI units (m, m/s, s). ``index`` is the profile's position in a batch, else None.
    """

    def __init__(self, message: str, bound: str, value: float, limit: float,
                 index: int | None = None):
        self.bound = bound
        self.value = float(value)
        self.limit = float(limit)
        self.excess = abs(self.value - self.limit)
        self.index = index
        super().__init__(message)


class CurveError(MotionError):
    """A NURBS curve cannot be built from the given points, weights or knots."""


# --- robot programs (controller.language) -------------------------------------------------


class ProgramError(ControllerError):
    """A mistake in a robot program, found by the lexer, parser, checker or interpreter.

    ``file`` is the program's name or path, ``line`` and ``column`` are 1-based and point into
    the text, ``source_line`` is that line's text (without its line break): the program's own
    string, shared, never copied, so an error costs the same whatever the line's length.
    ``str(err)`` is ``file:line:col: message`` followed by the source line and a caret under
    the column, as a compiler prints it; it is rendered when printed, and of a long line only
    a window around the caret is shown (:func:`excerpt`).
    """

    def __init__(self, message: str, file: str, line: int, column: int, source_line: str = ""):
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.source_line = source_line
        super().__init__(message)

    def __str__(self) -> str:
        return self.render()

    @property
    def location(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"

    def render(self) -> str:
        head = f"{self.location}: {_shorten(self.message)}"
        if not self.source_line:
            return head
        shown, caret = excerpt(self.source_line, self.column)
        return f"{head}\n    {shown}\n    {' ' * (caret - 1)}^"

    def as_dict(self) -> dict:
        """The fields the runtime API sends (``check_program``'s ``data.errors``): of the source
        line only the window around the error (:func:`excerpt`), ``caret`` its column in it,
        and the message as printed, so that an error's size never grows with its line."""
        shown, caret = excerpt(self.source_line, self.column) if self.source_line else ("", self.column)
        return {"file": self.file, "line": self.line, "column": self.column,
                "message": _shorten(self.message), "source_line": shown, "caret": caret}


#: Characters of the source line an error prints around its caret (the window of a long line;
#: ``controller.language.limits`` lists it with the program limits).
ERROR_WINDOW = 100


def excerpt(line: str, column: int) -> tuple[str, int]:
    """The part of ``line`` an error prints and the 1-based caret column in it.

    A line up to :data:`ERROR_WINDOW` characters is shown whole; of a
    longer one the window around ``column``, with "..." where text is left out. Tabs show as
    one space each, so the caret stays under its character.
    """
    if len(line) <= ERROR_WINDOW:
        return line.expandtabs(1), column
    start = max(0, min(column - 1 - ERROR_WINDOW // 2, len(line) - ERROR_WINDOW))
    end = start + ERROR_WINDOW
    head = "..." if start > 0 else ""
    tail = "..." if end < len(line) else ""
    return head + line[start:end].expandtabs(1) + tail, column - start + len(head)


def _shorten(message: str) -> str:
    """A message as printed: one that quotes a very long token (a 20,000-digit number) keeps
    its beginning and its end (the advice), with "..." between."""
    if len(message) <= 4 * ERROR_WINDOW:
        return message
    return message[:2 * ERROR_WINDOW] + " ... " + message[-ERROR_WINDOW:]


class ProgramErrors(ProgramError):
    """Every error found in one or more program files, reported together.

    ``errors`` lists them in file and line order; the attributes of the first one are this
    exception's own (``file``, ``line``, ...), so code that expects one ``ProgramError`` still
    gets a useful position.
    """

    def __init__(self, errors: list[ProgramError]):
        if not errors:
            raise ValueError("ProgramErrors needs at least one error")
        self.errors = list(errors)
        first = self.errors[0]
        super().__init__(first.message, first.file, first.line, first.column, first.source_line)

    def render(self) -> str:
        return "\n".join(e.render() for e in self.errors)


class MoreErrors(ProgramError):
    """Stands for the errors of a program beyond the number reported
    (``controller.language.limits.MAX_ERRORS``): "and N more errors", at the first of them.

    ``count`` is how many were left out.
    """

    def __init__(self, count: int, file: str, line: int, column: int):
        self.count = count
        plural = "s" if count != 1 else ""
        super().__init__(f"and {count} more error{plural} not shown: correct the ones above "
                         "and check again", file, line, column)


# --- the virtual controller (controller.runtime) ------------------------------------------


class CabinetError(ControllerError):
    """Base of what the virtual controller refuses; the text says why and what to do."""


class ConnectionLost(CabinetError):
    """The connection to the cabinet closed (or never opened): says where to and why."""


class CommandError(CabinetError):
    """A malformed, unknown or unauthorised API command (names the command and the argument)."""


class TransitionError(CabinetError):
    """A state change the cabinet's state machine does not allow (says from, to and what to do)."""


class ModeError(CabinetError):
    """A command the operating mode or the enabling switch does not allow now."""


class JogError(CabinetError):
    """A jog that cannot start or had to stop (joint limit, singularity, unreachable)."""


class CellFileError(ControllerError):
    """A cell file (simulated peripherals, ``programs/cell.yaml``) that cannot be used; the
    text starts with ``file:line:`` and says what to write instead."""


# --- motion planning ----------------------------------------------------------------------


class PlanningError(ControllerError):
    """A motion cannot be planned; raised before any motion is produced.

    ``source`` is the move's :class:`~controller.planner.requests.SourceRef` (or None),
    ``move`` a short description of the instruction (``"MOVL P3"``), ``reason`` one of
    ``"unreachable"``, ``"joint_limit"``, ``"singular"``, ``"invalid"``, ``"torque"`` (a
    joint would need more than its peak torque however slowly the move went);
    ``position`` the TCP position [m] (3,) of the offending sample and ``fraction`` its place
    along the move (0 = start, 1 = end), when known; ``joint`` the 1-based joint to blame.
    """

    def __init__(self, message: str, *, reason: str, move: str = "", source=None,
                 position=None, fraction: float | None = None, joint: int | None = None):
        self.reason = reason
        self.move = move
        self.source = source
        self.position = position
        self.fraction = fraction
        self.joint = joint
        where = f"{source}: " if source is not None else ""
        what = f"{move}: " if move else ""
        super().__init__(f"{where}{what}{message}")


# --- CANopen bus, master and emulated drives ------------------------------------------------


class BusError(ControllerError):
    """Base of CANopen bus failures (master, drives, bus configuration, bus logs).

    ``axis`` is the 1-based axis (node) to blame when one is, else None.
    """

    def __init__(self, message: str, axis: int | None = None):
        self.axis = axis
        super().__init__(message)


class BusConfigError(BusError):
    """A bus setting or a drive's object dictionary is invalid (names the setting or object)."""


class BridgeError(BusError):
    """A client of the socketcand bridge (``controller.canbridge``) sent an element the bridge
    cannot carry out; the message is what the client is answered (``< error ... >``)."""


class BusTimeoutError(BusError):
    """A node did not answer in time (boot-up, SDO, PDO); names the axis and what was awaited."""


class DriveStateError(BusError):
    """A drive did not reach the CiA 402 state asked for.

    ``state`` is the state it stuck in (``"FAULT"``, ``"SWITCH ON DISABLED"``...), ``wanted``
    the state asked for, ``code`` the drive's last EMCY/error code (0x603F) when it has one.
    """

    def __init__(self, message: str, axis: int, state: str, wanted: str, code: int | None = None):
        self.state = state
        self.wanted = wanted
        self.code = code
        super().__init__(message, axis)
