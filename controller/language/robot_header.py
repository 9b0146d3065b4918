"""The ``ROBOT <name>`` header: the arm a program was taught on, and the check that refuses it
on another one (its points are that arm's joints and reach)."""

from __future__ import annotations

from pathlib import Path

from controller.errors import ProgramError
from controller.language import nodes as n
from controller.language.syntax import LineError


class RobotHeaderParser:
    """Parser mixin: the optional ``ROBOT <name>`` line before ``PROGRAM``."""

    def robot_header(self) -> tuple[str, int, int] | None:
        """``(name as written, line, column)`` of a ``ROBOT`` line at the cursor, or None."""
        if self.i >= len(self.lines) or self.first_word() != "ROBOT":
            return None
        cur = self.cursor()
        cur.next()
        header = None
        try:
            tok = cur.expect_name("the robot's name after ROBOT (a name `controller robot list` shows)")
            cur.finish()
            header = (tok.text, cur.line, tok.column)
        except LineError as fail:
            self.errors.append(fail.error)
        self.i += 1
        self.skip_blank()
        return header


def robot_keys(robot) -> set[str]:
    """The names a ``ROBOT`` header may give for ``robot``: its file's stem and its name with
    every other character than letters and digits as ``_``, lower case."""
    slug = "".join(c if c.isalnum() else "_" for c in robot.name.lower()).strip("_")
    return {Path(robot.description.source).stem.lower(), slug}


def robot_errors(program: n.Program, robot) -> list[ProgramError]:
    """The error of a program taught on another robot than ``robot`` (none without a header)."""
    if program.robot is None or robot is None:
        return []
    name, line, column = program.robot
    if name.lower() in robot_keys(robot):
        return []
    here = Path(robot.description.source).stem
    return [ProgramError(f"this program was taught on {name}, but the controller's robot is {here} "
                         f"({robot.name}): run it with --robot {name}, or re-teach its points on "
                         f"{here} and change this line to ROBOT {here}", program.file, line, column,
                         program.lines[line - 1])]
