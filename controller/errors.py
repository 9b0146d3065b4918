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
