"""Program files: reading (UTF-8), checking, atomic saving, teaching points, and the folder of
programs that CALL looks in.

A program is kept as the exact text it was read from, so saving an unmodified program writes
the same bytes back, comments and formatting included. Teaching a point replaces (or adds)
exactly one line of the POINTS table and leaves every other byte alone.
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import numpy as np

from controller.errors import ProgramError, ProgramErrors
from controller.language import nodes as n
from controller.language.checker import check_program
from controller.language.robot_header import robot_errors
from controller.language.errorlog import merge
from controller.language.lexer import split_lines, split_lines_keepends
from controller.language.limits import MAX_TEXT_CHARS
from controller.language.names import check_name, name_problem
from controller.language.parser import parse_program
from controller.language.points import Reach, matrix_to_cart
from controller.language.syntax import KEYWORDS
from controller.outputs import write_atomic  # noqa: F401 - re-exported: the language saves through it

SUFFIX = ".prg"
#: The temporary file of an interrupted :func:`write_atomic` of NAME.prg: ``.NAME.prg.XXXXXXXX.tmp``
#: (``tempfile.mkstemp`` puts 8 characters of ``[a-z0-9_]`` in the middle).
_TEMPORARY_RE = re.compile(r"\.(?P<target>.+\.prg)\.[a-z0-9_]{8}\.tmp")
#: A temporary file younger than this [s] may belong to a save still running.
TEMPORARY_AGE = 10.0


def read_text(path: str | Path) -> str:
    """A program file's text; undecodable bytes are a ProgramError at their line and column.

    Lines are counted as the lexer counts them (``\\n``, ``\\r\\n`` and ``\\r`` each break
    one). A file larger than a program may be (``MAX_TEXT_CHARS``) is refused unread.
    """
    path = Path(path)
    try:
        with path.open("rb") as f:
            data = f.read(4 * MAX_TEXT_CHARS + 1)       # UTF-8: at most 4 bytes a character
    except FileNotFoundError:
        raise ProgramError("no such program file", str(path), 1, 1) from None
    except OSError as exc:
        raise ProgramError(f"cannot read the file: {exc.strerror}", str(path), 1, 1) from None
    if len(data) > 4 * MAX_TEXT_CHARS:
        raise ProgramError(f"the file is larger than a program may be ({MAX_TEXT_CHARS} "
                           "characters): split it into programs that CALL each other",
                           str(path), 1, 1)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        # The bytes before the first bad one are valid UTF-8.
        lines = split_lines_keepends(data[:exc.start].decode("utf-8"))
        ended = bool(lines) and lines[-1].endswith(("\n", "\r"))
        line = len(lines) + (1 if ended or not lines else 0)
        column = 1 if ended or not lines else len(lines[-1]) + 1
        shown = split_lines(data[exc.start:].decode("utf-8", errors="replace"))[:1]
        raise ProgramError(f"this file is not UTF-8 text (byte 0x{data[exc.start]:02X}): save "
                           "it as UTF-8", str(path), line, column,
                           (lines[-1] if lines and not ended else "") + (shown[0] if shown else "")
                           ) from None


def check_text(text: str, file: str, robot=None,
               library=None) -> tuple[n.Program, list[ProgramError]]:
    """Parse and check; return the program and every error (syntax and checker) in line order,
    at most MAX_ERRORS of them and then one MoreErrors ("and N more errors")."""
    program, errors = parse_program(text, file)
    return program, merge(errors, check_program(program, robot, library), robot_errors(program, robot))


def load(path: str | Path, robot=None, library=None) -> n.Program:
    """Read, parse and check a program file; raise :class:`ProgramErrors` with every error."""
    program, errors = check_text(read_text(path), str(path), robot, library)
    if errors:
        raise ProgramErrors(errors)
    return program


def save(program: n.Program | str, path: str | Path) -> None:
    """Save a program (its exact source text) or a text atomically."""
    write_atomic(path, program.source if isinstance(program, n.Program) else program)


# --- teaching --------------------------------------------------------------------------------


def _fmt(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def point_line(name: str, cart: np.ndarray | None, joint_deg: np.ndarray | None,
               conf: str | None) -> str:
    """The text of one point-table entry (no indentation, no line break)."""
    parts = [f"{name} ="]
    if cart is not None:
        parts.append("CART(" + ", ".join(_fmt(v, 3) for v in cart) + ")")
    if conf:
        parts.append(f"CONF={conf}")
    if joint_deg is not None:
        parts.append("JOINT(" + ", ".join(_fmt(v, 5) for v in joint_deg) + ")")
    return " ".join(parts)


def taught_line(name: str, q: np.ndarray, robot, world2frame: np.ndarray | None = None,
                tool: np.ndarray | None = None) -> str:
    """The point-table entry for joints ``q`` (6,) [rad]: JOINT exact, CART readable (in the
    frame ``world2frame``, for ``tool``), CONF the arm configuration."""
    q = np.asarray(q, dtype=float)
    if q.shape != (6,):
        raise ValueError(f"q must have shape (6,), got {q.shape}")
    world2tcp = robot.fk(q, tool=tool)
    frame2tcp = world2tcp if world2frame is None else np.linalg.inv(world2frame) @ world2tcp
    conf = Reach(robot).configuration_of(q)
    return point_line(name, matrix_to_cart(frame2tcp), np.degrees(q), conf)


def set_point_line(text: str, name: str, entry: str, file: str = "<program>") -> str:
    """``text`` with the POINTS entry of ``name`` replaced by ``entry`` (or added after the last
    entry), every other byte unchanged. A comment at the end of a replaced line is kept."""
    check_name(name, "point", file)
    program, _ = parse_program(text, file)
    lines = split_lines_keepends(text)
    newline = "\r\n" if "\r\n" in text else "\n"
    pdef = program.points.get(name.upper())
    if pdef is not None and pdef.kind in ("TOOL", "FRAME"):
        raise ProgramError(f"{pdef.text} is a {pdef.kind.lower()} in the POINTS table: teach the "
                           "point under another name", file, pdef.line, pdef.column,
                           program.lines[pdef.line - 1])
    if pdef is not None:
        old = lines[pdef.line - 1]
        body = old.rstrip("\r\n")
        ending = old[len(body):]
        indent = body[:len(body) - len(body.lstrip())]
        comment = _trailing_comment(body)
        lines[pdef.line - 1] = indent + entry + (f"  {comment}" if comment else "") + ending
        return "".join(lines)
    if program.points_line is None:
        if lines and not lines[-1].endswith(("\n", "\r")):
            lines[-1] += newline
        return "".join(lines) + f"{newline}POINTS{newline}  {entry}{newline}"
    after = program.point_lines[-1] if program.point_lines else program.points_line
    ref = lines[program.point_lines[-1] - 1] if program.point_lines else "  "
    indent = ref[:len(ref) - len(ref.lstrip())] if program.point_lines else "  "
    if not lines[after - 1].endswith(("\n", "\r")):
        lines[after - 1] += newline
    lines.insert(after, indent + entry + newline)
    return "".join(lines)


def _trailing_comment(line: str) -> str:
    """The ``; ...`` comment at the end of a point line (points contain no ';' otherwise)."""
    i = line.find(";")
    return line[i:].rstrip() if i >= 0 else ""


def teach_point(path: str | Path, name: str, q: np.ndarray, robot,
                world2frame: np.ndarray | None = None, tool: np.ndarray | None = None) -> str:
    """Store joints ``q`` (6,) [rad] as point ``name`` in a program file and save it atomically.

    Adds or replaces exactly one line of the POINTS table; returns the new entry's text.
    A name that cannot name a point (:func:`~controller.language.names.check_name`) is refused
    before the file is read.
    """
    path = Path(path)
    check_name(name, "point", str(path))
    text = read_text(path)
    entry = taught_line(name, q, robot, world2frame, tool)
    write_atomic(path, set_point_line(text, name, entry, str(path)))
    return entry


# --- the programs folder ---------------------------------------------------------------------


def remove_stale_temporaries(folder: str | Path, min_age: float = TEMPORARY_AGE) -> list[Path]:
    """Delete what interrupted saves left in ``folder``; return the paths deleted.

    Only regular files named as :func:`write_atomic` names its temporary files
    (``.NAME.prg.XXXXXXXX.tmp``), owned by this user and not modified for ``min_age`` seconds
    (a younger one may belong to a save still running) are ours; nothing else is touched.
    """
    folder = Path(folder)
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    now = time.time()
    for entry in entries:
        if not entry.name.startswith(".") or _TEMPORARY_RE.fullmatch(entry.name) is None:
            continue
        try:
            st = entry.stat(follow_symlinks=False)
            if not entry.is_file(follow_symlinks=False) or st.st_uid != os.getuid() \
                    or now - st.st_mtime < min_age:
                continue
            os.unlink(entry.path)
        except OSError:
            continue
        removed.append(Path(entry.path))
    return removed


class ProgramLibrary:
    """The folder of ``*.prg`` files: finds a program by name for CALL, loads and checks it.

    Names are case-insensitive (``CALL Pick`` finds ``pick.prg``). Results are cached until any
    file of the folder changes, so an edited program (or one it calls) is checked again.
    Opening the folder removes the temporary files that interrupted saves left in it
    (:func:`remove_stale_temporaries`).
    """

    def __init__(self, folder: str | Path, robot=None):
        self.folder = Path(folder)
        self.robot = robot
        self.removed = remove_stale_temporaries(self.folder)
        self._cache: dict[Path, tuple[n.Program, list[ProgramError]]] = {}
        self._busy: set[Path] = set()
        self._folder_stamp: tuple = ()
        self._table: tuple | None = None      # (stamp, CellTable, errors) of tools.yaml

    def names(self) -> list[str]:
        """The programs of the folder: the ``*.prg`` files whose stem can name a program (a
        file ``evil\\n.prg`` cannot be CALLed or loaded, so it is not listed)."""
        return sorted(p.stem for p in self.folder.glob(f"*{SUFFIX}")
                      if name_problem(p.stem, "program") is None)

    def path(self, name: str) -> Path | None:
        """The file of program ``name``, or None; a name that cannot name a program
        (:mod:`~controller.language.names`) is never looked up."""
        if name_problem(name, "program") is not None:
            return None
        exact = self.folder / f"{name}{SUFFIX}"
        if exact.exists():
            return exact
        for p in self.folder.glob(f"*{SUFFIX}"):
            if p.stem.upper() == name.upper():
                return p
        return None

    def exists(self, name: str) -> bool:
        return self.path(name) is not None

    def describe(self, name: str) -> str:
        return f"{name.lower()}{SUFFIX} in {self.folder}"

    def cell_table(self):
        """The cell's named tools and frames (``tools.yaml`` in the folder) and the problems of
        that file: ``(CellTable, [ProgramError, ...])``; re-read when the file changes."""
        # cell_table reads files with read_text: imported here, not at the top
        from controller.language.cell_table import (CellTable, parse_table, read_table_text,
                                                    table_path)

        path = table_path(self.folder)
        stamp = self._file_stamp(path)
        if self._table is None or self._table[0] != stamp:
            try:
                text = read_table_text(path)
                table, errors = (CellTable(str(path)), []) if text is None else \
                    parse_table(text, str(path))
            except ProgramError as exc:
                table, errors = CellTable(str(path)), [exc]
            self._table = (stamp, table, errors)
        return self._table[1], self._table[2]

    @staticmethod
    def _file_stamp(path: Path) -> tuple:
        try:
            st = path.stat()
        except OSError:
            return ()
        return (path.name, st.st_size, st.st_mtime_ns)

    def _stamp(self) -> tuple:
        """Names, sizes and modification times of every program in the folder and of its table
        of tools and frames (the checks depend on both)."""
        from controller.language.cell_table import table_path

        out = [self._file_stamp(table_path(self.folder))]
        for p in sorted(self.folder.glob(f"*{SUFFIX}")):
            try:
                st = p.stat()
            except OSError:
                continue
            out.append((p.name, st.st_size, st.st_mtime_ns))
        return tuple(out)

    def _entry(self, path: Path) -> tuple[n.Program | None, list[ProgramError]]:
        # A program's check depends on the programs it CALLs: any change in the folder
        # (an edit, a new or deleted file) checks everything again.
        stamp = self._stamp()
        if stamp != self._folder_stamp:
            self._cache.clear()
            self._folder_stamp = stamp
        hit = self._cache.get(path)
        if hit is not None:
            return hit
        if path in self._busy:          # a CALL cycle: the outer check reports it
            return None, []
        self._busy.add(path)
        try:
            try:
                program, errors = check_text(read_text(path), str(path), self.robot, self)
            except ProgramError as exc:
                program, errors = None, [exc]
        finally:
            self._busy.discard(path)
        if program is not None:
            self._cache[path] = (program, errors)
        return program, errors

    def errors_of(self, name: str) -> list[ProgramError]:
        path = self.path(name)
        if path is None:
            return []
        return self._entry(path)[1]

    def load(self, name: str) -> n.Program:
        """The checked program ``name``; raises :class:`ProgramErrors` if it has any error."""
        path = self.path(name)
        if path is None:
            raise ProgramError(f"no program {self.describe(name)}", name, 1, 1)
        program, errors = self._entry(path)
        if errors:
            raise ProgramErrors(errors)
        return program
