"""Program files: reading (UTF-8), checking, atomic saving, teaching points, and the folder of
programs that CALL looks in.

A program is kept as the exact text it was read from, so saving an unmodified program writes
the same bytes back, comments and formatting included. Teaching a point replaces (or adds)
exactly one line of the POINTS table and leaves every other byte alone.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

import numpy as np

from controller.errors import ProgramError, ProgramErrors
from controller.language import nodes as n
from controller.language.checker import check_program
from controller.language.lexer import split_lines_keepends
from controller.language.parser import parse_program
from controller.language.points import Reach, matrix_to_cart
from controller.language.syntax import KEYWORDS
from controller.outputs import file_mode

SUFFIX = ".prg"
_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def read_text(path: str | Path) -> str:
    """A program file's text; undecodable bytes are a ProgramError at their line and column."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ProgramError("no such program file", str(path), 1, 1) from None
    except OSError as exc:
        raise ProgramError(f"cannot read the file: {exc.strerror}", str(path), 1, 1) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = data[:exc.start].decode("utf-8", errors="replace")
        line = before.count("\n") + 1
        column = len(before) - (before.rfind("\n") + 1) + 1
        raise ProgramError(f"this file is not UTF-8 text (byte 0x{data[exc.start]:02X}): save "
                           "it as UTF-8", str(path), line, column) from None


def check_text(text: str, file: str, robot=None,
               library=None) -> tuple[n.Program, list[ProgramError]]:
    """Parse and check; return the program and every error (syntax and checker) in line order."""
    program, errors = parse_program(text, file)
    errors = errors + check_program(program, robot, library)
    seen, unique = set(), []
    for e in sorted(errors, key=lambda e: (e.line, e.column)):
        if (e.line, e.column, e.message) not in seen:
            seen.add((e.line, e.column, e.message))
            unique.append(e)
    return program, unique


def load(path: str | Path, robot=None, library=None) -> n.Program:
    """Read, parse and check a program file; raise :class:`ProgramErrors` with every error."""
    program, errors = check_text(read_text(path), str(path), robot, library)
    if errors:
        raise ProgramErrors(errors)
    return program


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` so that readers see the old or the new file, never a
    part: write a temporary file in the same folder, fsync it, rename it over the old one."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.fchmod(fd, file_mode())   # mkstemp makes 0600; the user's umask decides
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    try:
        dir_fd = os.open(path.parent, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(dir_fd)
    except OSError:
        pass
    finally:
        os.close(dir_fd)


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
    if not _NAME_RE.match(name) or name.upper() in KEYWORDS:
        raise ProgramError(f"'{name}' cannot name a point: use letters, digits and _, starting "
                           "with a letter, and no keyword", file, 1, 1)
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
    """
    path = Path(path)
    text = read_text(path)
    entry = taught_line(name, q, robot, world2frame, tool)
    write_atomic(path, set_point_line(text, name, entry, str(path)))
    return entry


# --- the programs folder ---------------------------------------------------------------------


class ProgramLibrary:
    """The folder of ``*.prg`` files: finds a program by name for CALL, loads and checks it.

    Names are case-insensitive (``CALL Pick`` finds ``pick.prg``). Results are cached until any
    file of the folder changes, so an edited program (or one it calls) is checked again.
    """

    def __init__(self, folder: str | Path, robot=None):
        self.folder = Path(folder)
        self.robot = robot
        self._cache: dict[Path, tuple[n.Program, list[ProgramError]]] = {}
        self._busy: set[Path] = set()
        self._folder_stamp: tuple = ()

    def names(self) -> list[str]:
        return sorted(p.stem for p in self.folder.glob(f"*{SUFFIX}"))

    def path(self, name: str) -> Path | None:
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

    def _stamp(self) -> tuple:
        """Names, sizes and modification times of every program in the folder."""
        out = []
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
