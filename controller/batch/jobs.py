"""The jobs of a batch: each program × each variant, with the files its run reads.

A job carries its files' bytes (a :class:`Bundle`: the program, the programs it CALLs, the
folder's ``tools.yaml``, the cell file and the robot file), not paths: a worker on another
machine runs it without a shared file system, and the cache key is a hash of exactly what the
run reads (:mod:`controller.batch.cache`). The worker writes the bundle into a folder of its
own (:meth:`Bundle.write`) and runs the program there as ``controller run`` would in the
original folder; messages name the original files again (:meth:`Bundle.map_message`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from controller.cli_support import resolve_program
from controller.errors import ControllerError
from controller.language import nodes as n
from controller.language.limits import MAX_TEXT_CHARS
from controller.language.parser import parse_program
from controller.robot.description import resolve_robot_path
from controller.batch.variants import AXES, RunSettings, settings_of, variant_label

SUFFIX = ".prg"
TOOLS_NAME = "tools.yaml"
CELL_NAME = "cell.yaml"
#: Largest file a bundle takes [bytes] (a program's limit: 4 bytes per character of UTF-8).
MAX_FILE_BYTES = 4 * MAX_TEXT_CHARS
#: Most program files one job reads (its CALL tree).
MAX_FILES = 256
#: Most jobs in one batch (programs × variants).
MAX_JOBS = 20_000


def read_limited(path: Path, what: str, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of ``path``, refused beyond ``limit`` bytes (never read further)."""
    try:
        with path.open("rb") as f:
            data = f.read(limit + 1)
    except OSError as exc:
        raise ControllerError(f"{path}: cannot read the {what}: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise ControllerError(f"{path}: the {what} is larger than {limit} bytes")
    return data


def _calls(statements: list) -> list[str]:
    """The names CALLed anywhere in ``statements`` (in IF, WHILE, FOR and LOOP bodies too)."""
    out: list[str] = []
    stack = list(reversed(statements))
    while stack:
        s = stack.pop()
        if isinstance(s, n.Call):
            out.append(s.name)
        for attr in ("then", "orelse", "body"):
            stack.extend(reversed(getattr(s, attr, None) or []))
    return out


def _program_file(folder: Path, name: str) -> Path | None:
    """``folder/NAME.prg``, the name matched case-insensitively as CALL does."""
    exact = folder / f"{name.lower()}{SUFFIX}"
    if exact.is_file():
        return exact
    return next((p for p in sorted(folder.glob(f"*{SUFFIX}")) if p.stem.upper() == name.upper()), None)


def call_tree(path: Path) -> dict[str, bytes]:
    """``{file name: bytes}`` of ``path`` and every program it CALLs, directly or not (a file
    that does not parse calls nothing here: its run fails on its own error)."""
    files: dict[str, bytes] = {}
    todo = [path]
    while todo:
        p = todo.pop()
        if p.name in files:
            continue
        if len(files) >= MAX_FILES:
            raise ControllerError(f"{path}: CALLs more than {MAX_FILES} programs")
        data = files[p.name] = read_limited(p, "program")
        try:
            program, _ = parse_program(data.decode("utf-8"), str(p))
        except (UnicodeDecodeError, ControllerError):
            continue
        for name in _calls(program.body):
            called = _program_file(p.parent, name)
            if called is not None and called.name not in files:
                todo.append(called)
    return dict(sorted(files.items()))


@dataclass(frozen=True)
class Bundle:
    """The files of one run: ``programs`` ``{file name: bytes}`` of the program folder
    (``tools.yaml`` among them when the folder has one), the cell file and the robot file."""

    folder: str                       # the programs folder as the user named it
    program: str                      # the program's name (its file's stem)
    programs: tuple[tuple[str, bytes], ...]
    cell: tuple[str, bytes] | None    # (path as given, bytes)
    robot: tuple[str, bytes]          # (path, bytes)

    def digest_parts(self) -> list[tuple[str, bytes]]:
        """Every (role/name, bytes) the run reads, for the cache key."""
        parts = [(f"programs/{name}", data) for name, data in self.programs]
        if self.cell is not None:
            parts.append(("cell", self.cell[1]))
        parts.append(("robot", self.robot[1]))
        return parts

    def write(self, root: Path) -> tuple[Path, Path | None, Path]:
        """Write the files under ``root``; returns (programs folder, cell file, robot file)."""
        folder = root / "programs"
        folder.mkdir(parents=True)
        for name, data in self.programs:
            (folder / name).write_bytes(data)
        cell = None
        if self.cell is not None:
            (root / "cell").mkdir()
            cell = root / "cell" / Path(self.cell[0]).name
            cell.write_bytes(self.cell[1])
        (root / "robot").mkdir()
        robot = root / "robot" / Path(self.robot[0]).name
        robot.write_bytes(self.robot[1])
        return folder, cell, robot

    def map_message(self, text: str | None, root: Path) -> str | None:
        """``text`` with the worker's paths under ``root`` replaced by the original ones."""
        if text is None:
            return None
        if self.cell is not None:
            text = text.replace(str(root / "cell" / Path(self.cell[0]).name), self.cell[0])
        text = text.replace(str(root / "robot" / Path(self.robot[0]).name), self.robot[0])
        return text.replace(str(root / "programs") + "/", str(Path(self.folder)) + "/")


@dataclass
class Job:
    """One run of a batch: a program and one value per variant axis (``variant``)."""

    program: str                      # the program file as found (folder/name.prg)
    variant: dict[str, Any]
    settings: RunSettings
    bundle: Bundle
    name: str = field(init=False)

    def __post_init__(self) -> None:
        label = variant_label(self.variant)
        self.name = f"{self.program} [{label}]" if label else self.program


def find_programs(arguments: list[str]) -> list[Path]:
    """The program files of PROGRAMS or FOLDERS (a folder: its ``*.prg`` files, sorted);
    none given: ``./programs``. Each file once, in the order given."""
    out: list[Path] = []
    for arg in arguments or ["programs"]:
        path = Path(arg)
        if path.is_dir():
            found = sorted(p for p in path.glob(f"*{SUFFIX}") if p.is_file())
            if not found:
                raise ControllerError(f"{arg}: a folder without programs ({SUFFIX} files)")
            out += found
        else:
            out.append(resolve_program(arg))
    unique = list(dict.fromkeys(p.resolve() for p in out))
    if len(unique) > MAX_JOBS:
        raise ControllerError(f"{len(unique)} programs: a batch takes at most {MAX_JOBS}")
    keep = {p.resolve(): p for p in reversed(out)}
    return [keep[p] for p in unique]


def _cell_of(folder: Path, cell: str | None, no_cell: bool, cache: dict) -> tuple[str, bytes] | None:
    if no_cell:
        return None
    path = Path(cell) if cell is not None else folder / CELL_NAME
    if cell is None and not path.is_file():
        return None
    if path not in cache:
        cache[path] = (str(path), read_limited(path, "cell file"))
    return cache[path]


def make_jobs(programs: list[Path], axes: dict[str, list], base: RunSettings,
              cell: str | None = None, no_cell: bool = False) -> list[Job]:
    """The cross product of ``programs`` and the values of every axis in ``axes`` (an axis
    without values keeps ``base``'s setting and is not part of the jobs' names)."""
    if cell is not None and no_cell:
        raise ControllerError("--cell and --no-cell contradict each other; give one")
    given = [(a.name, axes[a.name]) for a in AXES if axes.get(a.name)]
    combos = list(itertools.product(*[values for _, values in given]))
    if len(programs) * len(combos) > MAX_JOBS:
        raise ControllerError(f"{len(programs)} programs × {len(combos)} variants: a batch takes at "
                              f"most {MAX_JOBS} jobs; split it")
    robots: dict[str, tuple[str, bytes]] = {}
    cells: dict = {}
    jobs = []
    for path in programs:
        files = call_tree(path)
        tools = path.parent / TOOLS_NAME
        if tools.is_file():
            files[TOOLS_NAME] = read_limited(tools, "tools file")
        cell_file = _cell_of(path.parent, cell, no_cell, cells)
        for combo in combos:
            variant = dict(zip([name for name, _ in given], combo))
            settings = settings_of(variant, base)
            if settings.robot not in robots:
                robot_path = resolve_robot_path(settings.robot)   # RobotFileError names the known ones
                robots[settings.robot] = (str(robot_path), read_limited(robot_path, "robot file"))
            bundle = Bundle(str(path.parent), path.stem, tuple(sorted(files.items())), cell_file,
                            robots[settings.robot])
            jobs.append(Job(str(path), variant, settings, bundle))
    return jobs
