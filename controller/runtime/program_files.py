"""The program-file commands of the cabinet: list, read, save, check, load, and teach.

A mixin of :class:`~controller.runtime.controller.VirtualController` like ``handlers.py``. All
of them are ``unlocked``: parsing, checking (with IK for reachability) and writing files happen
outside the cabinet's lock, which they take only to look at or change the cabinet's state.
"""

from __future__ import annotations

import re

import numpy as np

from controller.errors import CommandError, ProgramError, TransitionError
from controller.language import check_text
from controller.language.files import read_text, teach_point, write_atomic
from controller.runtime.states import State

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def unlocked(handler):
    """Mark a handler that takes the controller's lock itself, only around its state changes,
    so that its slow part (checking a program, planning, IK, files) never delays a cycle."""
    handler.unlocked = True
    return handler


class ProgramFileHandlers:
    """Mixin: the program-file commands (see the module docstring)."""

    # --- teach ------------------------------------------------------------------------------

    @unlocked
    def cmd_teach(self, session, program: str, point: str) -> dict:
        with self._lock:
            if self.machine.state in (State.RUNNING, State.JOGGING):
                raise TransitionError(f"teach: the robot is moving ({self.machine.state}); teach at rest")
            q = (self.q_cmd if self.feedback.enabled else np.asarray(self.feedback.position, dtype=float)).copy()
        path = self._program_path(program, must_exist=True)
        entry = teach_point(path, point, q, self.robot)
        self.log(f"taught {point} in {path.name}: {entry}")
        return {"entry": entry, "path": str(path)}

    # --- program files ----------------------------------------------------------------------

    def _program_path(self, name: str, must_exist: bool):
        if not _NAME.match(name):
            raise CommandError(f"program name {name!r} is not valid: use letters, digits and _, "
                               "starting with a letter (no folders, no .prg)")
        path = self.library.path(name) or (self.programs_dir / f"{name}.prg")
        if must_exist and not path.exists():
            known = ", ".join(self.library.names()) or "none"
            raise CommandError(f"no program {name!r} in {self.programs_dir} (programs: {known})")
        return path

    @unlocked
    def cmd_list_programs(self, session) -> dict:
        return {"programs": self.library.names()}

    @unlocked
    def cmd_read_program(self, session, program: str) -> dict:
        path = self._program_path(program, must_exist=True)
        return {"text": read_text(path), "path": str(path)}

    @unlocked
    def cmd_save_program(self, session, program: str, text: str) -> dict:
        path = self._program_path(program, must_exist=False)
        with self._lock:
            if self.run is not None and self.program_name == program and not self.run.finished:
                raise TransitionError(f"save_program: {program} is running or held; stop it first")
        self.programs_dir.mkdir(parents=True, exist_ok=True)
        write_atomic(path, text)
        _, errors = check_text(text, str(path), self.robot, self.library)
        return {"path": str(path), "errors": [e.as_dict() for e in errors]}

    @unlocked
    def cmd_check_program(self, session, program: str | None, text: str | None) -> dict:
        if program is not None:
            path = self._program_path(program, must_exist=True)
            text, file = read_text(path), str(path)
        else:
            file = "<text>"
        _, errors = check_text(text, file, self.robot, self.library)
        return {"errors": [e.as_dict() for e in errors]}

    def _may_load(self) -> None:
        if self.machine.state in (State.RUNNING, State.HELD) or (self.run is not None and not self.run.finished):
            raise TransitionError("load_program: a program is running or held; stop it first")

    @unlocked
    def cmd_load_program(self, session, program: str) -> dict:
        with self._lock:
            self._may_load()
        self._program_path(program, must_exist=True)
        try:
            prog = self.library.load(program)      # parse and check: outside the lock
        except ProgramError as exc:
            render = exc.render() if hasattr(exc, "render") else str(exc)
            raise CommandError(f"load_program: {program} has errors; fix them first:\n{render}") from None
        with self._lock:
            self._may_load()
            self.program, self.program_name, self.run = prog, program, None
            self.program_state = "ready"
            self.log(f"program {program} loaded")
        return {"program": program}
