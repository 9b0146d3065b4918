"""Autosave copies of the editor's unsaved text, so a crash of the pendant loses no edits.

One JSON file per program in the per-user state folder (``$XDG_STATE_HOME/sr4c-pendant/autosave``,
by default ``~/.local/state/sr4c-pendant/autosave``): the program's name, where the controller
keeps it (``read_program``'s ``path``, so two cabinets' ``demo`` do not mix), the text and the
wall-clock time it was copied. Written atomically (a temporary file in the same folder, fsync,
rename), removed once the program is saved or its edits are discarded.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

from controller.outputs import write_atomic as save_atomically

MAX_TEXT = 1_000_000  # characters: an autosave larger than any program is not read back


def state_folder() -> Path:
    """The pendant's per-user state folder (XDG base directory rules)."""
    base = os.environ.get("XDG_STATE_HOME") or str(Path.home() / ".local" / "state")
    return Path(base) / "sr4c-pendant"


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` so that a reader sees the old or the new file, never a part of one."""
    path.parent.mkdir(parents=True, exist_ok=True)
    save_atomically(path, text)


@dataclass(frozen=True)
class AutosaveCopy:
    program: str
    where: str  # the program file's path on the controller's side ("" when unknown)
    text: str
    wall: float  # Unix time of the copy

    @property
    def when(self) -> str:
        return time.strftime("%H:%M:%S", time.localtime(self.wall))


class Autosave:
    """The autosave copies in ``folder`` (default: :func:`state_folder` / ``autosave``)."""

    def __init__(self, folder: Path | None = None) -> None:
        self.folder = folder or state_folder() / "autosave"

    def _file(self, program: str, where: str) -> Path:
        digest = hashlib.sha1(f"{where}\0{program}".encode()).hexdigest()[:12]
        return self.folder / f"{program}-{digest}.json"

    def write(self, program: str, where: str, text: str) -> None:
        """Keep ``text`` as the unsaved copy of ``program`` (raises OSError if the folder is not writable)."""
        data = {"program": program, "where": where, "text": text, "wall": time.time()}
        write_atomic(self._file(program, where), json.dumps(data))

    def read(self, program: str, where: str) -> AutosaveCopy | None:
        """The copy of ``program``, or None if there is none (or it cannot be read)."""
        path = self._file(program, where)
        try:
            if path.stat().st_size > 4 * MAX_TEXT:
                return None
            data = json.loads(path.read_text(encoding="utf-8"))
            text = data["text"]
            if not isinstance(text, str) or len(text) > MAX_TEXT:
                return None
            return AutosaveCopy(str(data["program"]), str(data.get("where", "")), text, float(data.get("wall", 0.0)))
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def remove(self, program: str, where: str) -> None:
        try:
            self._file(program, where).unlink()
        except FileNotFoundError:
            pass

    def all(self) -> list[AutosaveCopy]:
        """Every copy in the folder, newest first."""
        copies = []
        for path in sorted(self.folder.glob("*.json")) if self.folder.is_dir() else ():
            try:
                data = json.loads(path.read_text(encoding="utf-8"))
                copies.append(AutosaveCopy(str(data["program"]), str(data.get("where", "")), str(data["text"]), float(data.get("wall", 0.0))))
            except (OSError, ValueError, KeyError, TypeError):
                continue
        return sorted(copies, key=lambda c: -c.wall)
