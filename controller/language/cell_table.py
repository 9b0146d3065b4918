"""The cell's named tools and frames: reading ``tools.yaml`` beside the programs.

Programs select them by name (``TOOL gripper``, ``FRAME table``) as well as the TOOL(...) and
FRAME(...) entries of their own POINTS table; :meth:`ProgramLibrary.cell_table
<controller.language.files.ProgramLibrary.cell_table>` is how the checker and the interpreter
see them. The file, in mm and degrees like the POINTS table::

    # Tools and frames of the cell ...
    tools:
      gripper: [0, 0, 100, 0, 0, 0]     # x, y, z, rx, ry, rz of the TCP on the flange
    frames:
      table: [600, -200, 150, 0, 0, 90] # x, y, z, rx, ry, rz of the frame in the world

Every problem of the file is a :class:`~controller.errors.ProgramError` at its line and column
(collected into one :class:`~controller.errors.ProgramErrors`), as a program's errors are.
Writing the file (the calibrations store their results there) is :mod:`controller.teach.table`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from controller.errors import ProgramError, ProgramErrors
from controller.files_safe import compose_yaml
from controller.language import names
from controller.language.files import read_text
from controller.language.lexer import split_lines
from controller.language.points import cart_to_matrix

TABLE_FILE = "tools.yaml"
#: Sections of the file and the kind of entry each holds.
SECTIONS = {"tools": "TOOL", "frames": "FRAME"}
#: The built-in names: the robot file's tool and the world frame.
BUILT_IN = {"TOOL": "TOOL0", "FRAME": "WORLD"}
MAX_ENTRIES = 500
MAX_BYTES = 256 * 1024
#: Largest |x|, |y|, |z| [mm] and |rx|, |ry|, |rz| [deg] of an entry.
MAX_POSITION_MM = 10_000.0
MAX_ANGLE_DEG = 360.0


def name_problem(name: str, kind: str) -> str | None:
    """Why ``name`` cannot name a tool or frame (``kind`` "TOOL" or "FRAME"), or None: the
    language's one rule for names (:mod:`controller.language.names`), and not TOOL0 or WORLD."""
    what = kind.lower()
    problem = names.name_problem(name, what)
    if problem is None and name.upper() in BUILT_IN.values():
        problem = f"{name!r} cannot name a {what}: {name.upper()} is the built-in " \
                  f"{'tool' if name.upper() == 'TOOL0' else 'frame'}"
    return problem


@dataclass(frozen=True)
class Entry:
    """One named tool or frame: ``values`` are x, y, z [mm] and rx, ry, rz [deg]."""

    kind: str
    name: str
    values: tuple[float, ...]
    line: int = 0

    @property
    def transform(self) -> np.ndarray:
        """(4, 4) in metres: ``flange2tcp`` for a tool, ``world2frame`` for a frame."""
        return cart_to_matrix(list(self.values))


@dataclass(frozen=True)
class CellTable:
    """The named tools and frames of a cell, keyed by upper-case name (names are
    case-insensitive, as everywhere in the language)."""

    file: str = TABLE_FILE
    tools: dict[str, Entry] = field(default_factory=dict)
    frames: dict[str, Entry] = field(default_factory=dict)

    def section(self, kind: str) -> dict[str, Entry]:
        if kind not in BUILT_IN:
            raise ValueError(f"kind must be 'TOOL' or 'FRAME', got {kind!r}")
        return self.tools if kind == "TOOL" else self.frames

    def get(self, kind: str, name: str) -> Entry | None:
        return self.section(kind).get(name.upper())

    def transform(self, kind: str, name: str) -> np.ndarray | None:
        """The (4, 4) of a named tool or frame [m], None when there is none by that name."""
        entry = self.get(kind, name)
        return None if entry is None else entry.transform

    def names(self, kind: str) -> list[str]:
        """The names as written in the file, sorted."""
        return sorted((e.name for e in self.section(kind).values()), key=str.upper)


# --- reading -------------------------------------------------------------------------------


def table_path(folder: str | Path) -> Path:
    return Path(folder) / TABLE_FILE


def parse_table(text: str, file: str = TABLE_FILE) -> tuple[CellTable, list[ProgramError]]:
    """The table in ``text`` and every problem found (the table holds the entries that are fine)."""
    lines = split_lines(text)
    errors: list[ProgramError] = []

    def error(message: str, line: int, column: int = 1) -> None:
        source = lines[line - 1] if 1 <= line <= len(lines) else ""
        errors.append(ProgramError(message, file, line, max(1, min(column, len(source) + 1)),
                                   source))

    def at(node, message: str) -> None:
        error(message, node.start_mark.line + 1, node.start_mark.column + 1)

    table = CellTable(file)
    if len(text.encode("utf-8")) > MAX_BYTES:
        error(f"the file is larger than {MAX_BYTES // 1024} KiB: a cell's tools and frames "
              "need far less", 1)
        return table, errors
    try:
        root = compose_yaml(text, MAX_BYTES)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        problem = getattr(exc, "problem", None) or str(exc)
        error(f"not valid YAML: {problem}", mark.line + 1 if mark else 1,
              mark.column + 1 if mark else 1)
        return table, errors
    if root is None:
        return table, errors
    if not isinstance(root, yaml.MappingNode):
        at(root, "the file holds two sections, 'tools:' and 'frames:', each name: [x, y, z, "
                 "rx, ry, rz]")
        return table, errors
    seen_sections: set[str] = set()
    for key, value in root.value:
        section = key.value if isinstance(key, yaml.ScalarNode) else None
        if section not in SECTIONS:
            shown = f"unknown section '{section}'" if section is not None else \
                "a section is named by one word"
            at(key, f"{shown}: the sections are 'tools:' and 'frames:'")
            continue
        if section in seen_sections:
            at(key, f"section '{section}:' is given twice")
            continue
        seen_sections.add(section)
        kind = SECTIONS[section]
        if isinstance(value, yaml.ScalarNode) and value.value == "":
            continue                                    # an empty section
        if not isinstance(value, yaml.MappingNode):
            at(value, f"'{section}:' holds entries name: [x, y, z, rx, ry, rz]")
            continue
        if len(value.value) > MAX_ENTRIES:
            at(value, f"'{section}:' has {len(value.value)} entries, at most {MAX_ENTRIES}")
            continue
        entries = table.section(kind)
        for name_node, values_node in value.value:
            entry = _entry(kind, name_node, values_node, at)
            if entry is None:
                continue
            other = table.get("FRAME" if kind == "TOOL" else "TOOL", entry.name)
            if entry.name.upper() in entries:
                at(name_node, f"{kind.lower()} {entry.name} is defined twice (first at line "
                              f"{entries[entry.name.upper()].line})")
            elif other is not None:
                at(name_node, f"{entry.name} is already a {other.kind.lower()} (line "
                              f"{other.line}): a tool and a frame need different names")
            else:
                entries[entry.name.upper()] = entry
    return table, errors


def _entry(kind: str, name_node, values_node, at) -> Entry | None:
    what = kind.lower()
    if not isinstance(name_node, yaml.ScalarNode) or name_node.style not in (None, "'", '"'):
        at(name_node, f"a {what} name is one word, as in gripper: [0, 0, 100, 0, 0, 0]")
        return None
    name = name_node.value
    problem = name_problem(name, kind)
    if problem:
        at(name_node, problem)
        return None
    example = f"{name}: [x, y, z, rx, ry, rz] in mm and degrees"
    if not isinstance(values_node, yaml.SequenceNode) or len(values_node.value) != 6:
        count = f", got {len(values_node.value)}" if isinstance(values_node, yaml.SequenceNode) \
            else ""
        at(values_node, f"{what} {name} needs six values{count}: write {example}")
        return None
    values = []
    for i, node in enumerate(values_node.value):
        try:
            if not isinstance(node, yaml.ScalarNode) or node.style is not None:
                raise ValueError
            v = float(node.value)
        except ValueError:
            at(node, f"{what} {name}: '{getattr(node, 'value', '?')}' is not a number: write "
                     f"{example}")
            return None
        limit, unit = (MAX_POSITION_MM, "mm") if i < 3 else (MAX_ANGLE_DEG, "deg")
        if not np.isfinite(v) or abs(v) > limit:
            at(node, f"{what} {name}: {'xyz'[i % 3] if i < 3 else 'r' + 'xyz'[i - 3]} = "
                     f"{node.value} is outside -{limit:g} .. {limit:g} {unit}")
            return None
        values.append(v)
    return Entry(kind, name, tuple(values), name_node.start_mark.line + 1)


def read_table_text(path: str | Path) -> str | None:
    """The table file's text, None when it does not exist; unreadable or non-UTF-8 text is a
    :class:`ProgramError` at its position."""
    path = Path(path)
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise ProgramError(f"cannot read the file: {exc.strerror}", str(path), 1, 1) from None
    if size > MAX_BYTES:
        raise ProgramError(f"the file is larger than {MAX_BYTES // 1024} KiB: a cell's tools "
                           "and frames need far less", str(path), 1, 1)
    return read_text(path)


def load_table(path: str | Path) -> CellTable:
    """The table in ``path`` (empty when the file does not exist); raises :class:`ProgramErrors`
    with every problem of the file."""
    text = read_table_text(path)
    if text is None:
        return CellTable(str(path))
    table, errors = parse_table(text, str(path))
    if errors:
        raise ProgramErrors(errors)
    return table
