"""The program files of the cabinet: list, read, check, save, and the program loaded to run.

:class:`ProgramDesk` owns the programs folder's library and the loaded (checked) program; its
methods are the file commands of the command table. A save checks first (a crash of the
checker saves nothing) and writes atomically; the motion kernel is asked whether the program
may change now (``may_save``) and told when its cycle times measure another one.
"""

from __future__ import annotations

from pathlib import Path

from controller.errors import CommandError, ProgramError
from controller.language import ProgramLibrary, check_text
from controller.language.files import read_text, write_atomic
from controller.language.names import name_problem


def render(exc: Exception) -> str:
    """An error as printed: a program error with its caret lines."""
    return exc.render() if isinstance(exc, ProgramError) else str(exc)


class ProgramDesk:
    """The programs folder and the loaded program (see the module docstring).

    Parameters
    ----------
    cabinet : the VirtualController (its robot, its kernel port, its log).
    programs_dir : the folder of ``*.prg`` programs.
    """

    def __init__(self, cabinet, programs_dir: Path):
        self.cabinet = cabinet
        self.programs_dir = Path(programs_dir)
        self.library = ProgramLibrary(self.programs_dir, cabinet.robot)
        self.program = None            # the loaded, checked program
        self.program_name: str | None = None

    def path(self, name: str, must_exist: bool) -> Path:
        """The file of program ``name`` (a clear refusal for a bad name or a missing file)."""
        problem = name_problem(name, "program")       # the language's one rule for names
        if problem is not None:
            raise CommandError(f"program name is not valid: {problem} (give the name without folder or .prg)")
        path = self.library.path(name) or (self.programs_dir / f"{name}.prg")
        if must_exist and not path.exists():
            known = ", ".join(self.library.names()) or "none"
            raise CommandError(f"no program {name!r} in {self.programs_dir} (programs: {known})")
        return path

    def write(self, path: Path, text: str, what: str) -> None:
        """Save atomically; a folder that cannot be written is a refusal naming it, not a bug."""
        try:
            self.programs_dir.mkdir(parents=True, exist_ok=True)
            write_atomic(path, text)
        except OSError as exc:
            raise CommandError(f"{what}: cannot write {path.parent}: {exc.strerror or exc}; give the "
                               "pendant or the cabinet a programs folder you may write") from None

    def reload_if_loaded(self, program: str, why: str) -> None:
        """The loaded program's file changed (touch-up): load it again, as it is now."""
        if self.program_name != program:
            return
        try:
            self.program = self.library.load(program)
        except ProgramError as exc:
            self.cabinet.kernel_log(f"{why}: {program} no longer checks clean ({render(exc)}); fix it and "
                                    "load it again")

    # --- commands ---------------------------------------------------------------------------

    def list_programs(self, session) -> dict:
        return {"programs": self.library.names(), "folder": str(self.programs_dir.resolve())}

    def read_program(self, session, program: str) -> dict:
        path = self.path(program, must_exist=True)
        return {"text": read_text(path), "path": str(path)}

    def save_program(self, session, program: str, text: str) -> dict:
        c = self.cabinet
        path = self.path(program, must_exist=False)
        c.kernel_call("may_save", {"name": program})
        _, errors = check_text(text, str(path), c.robot, self.library)   # check first: a crash saves nothing
        self.write(path, text, "save_program")
        c.kernel_call("forget_cycles", {"name": program})
        return {"path": str(path), "errors": [e.as_dict() for e in errors]}

    def check_program(self, session, program: str | None, text: str | None) -> dict:
        if program is not None:
            path = self.path(program, must_exist=True)
            text, file = read_text(path), str(path)
        else:
            file = "<text>"
        _, errors = check_text(text, file, self.cabinet.robot, self.library)
        return {"errors": [e.as_dict() for e in errors]}

    def load_program(self, session, program: str) -> dict:
        c = self.cabinet
        path = self.path(program, must_exist=True)
        try:
            checked = self.library.load(program)          # parse and check, once
        except ProgramError as exc:
            raise CommandError(f"load_program: {program} has errors; fix them first:\n{render(exc)}") from None
        c.kernel_call("set_program", {"name": program})
        self.program, self.program_name = checked, program
        c.kernel_log(f"program {program} loaded")
        text = read_text(path)
        return {"program": program, "path": str(path), "text": text,
                "points": sorted(checked.points)}
