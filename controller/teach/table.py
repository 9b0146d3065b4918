"""Writing the cell's table of named tools and frames (``tools.yaml`` beside the programs).

The calibrations of :mod:`controller.teach` save their results here with :func:`store`: it
replaces (or adds) exactly one line and saves the file atomically; every other byte, comments
included, stays as it was. Reading the table (the file's format, its checks, lookups by name) is
:mod:`controller.language.cell_table`, re-exported here, since the programs' checker needs it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from controller.errors import ProgramError, ProgramErrors
from controller.language.cell_table import (BUILT_IN, MAX_ANGLE_DEG, MAX_BYTES, MAX_ENTRIES,
                                            MAX_POSITION_MM, SECTIONS, TABLE_FILE, CellTable,
                                            Entry, load_table, name_problem, parse_table,
                                            read_table_text, table_path)
from controller.language.files import write_atomic
from controller.language.lexer import split_lines_keepends
from controller.language.points import matrix_to_cart

__all__ = ["BUILT_IN", "MAX_ANGLE_DEG", "MAX_BYTES", "MAX_ENTRIES", "MAX_POSITION_MM", "SECTIONS",
           "TABLE_FILE", "CellTable", "Entry", "entry_line", "entry_values", "load_table",
           "name_problem", "parse_table", "read_table_text", "set_entry", "store", "table_path"]

_HEADER = ("# Tools and frames of the cell: TOOL name / FRAME name in the programs of this folder.\n"
           "# x, y, z, rx, ry, rz in mm and degrees (RPY Z-Y-X), as TOOL(...) and FRAME(...) in a\n"
           "# POINTS table: a tool is its TCP on the flange, a frame is a user frame in the world.\n")


def _fmt(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def entry_values(transform: np.ndarray) -> tuple[float, ...]:
    """A (4, 4) transform [m] as the six values of an entry (mm and degrees, rounded as written:
    0.001 mm and 0.0001 deg)."""
    T = np.asarray(transform, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"a tool or frame must be one finite (4, 4) transform, got shape {T.shape}")
    cart = matrix_to_cart(T)
    return tuple(float(_fmt(v, 3 if i < 3 else 4)) for i, v in enumerate(cart))


def entry_line(name: str, values: tuple[float, ...]) -> str:
    """``name: [x, y, z, rx, ry, rz]`` (no indentation, no line break)."""
    return f"{name}: [" + ", ".join(_fmt(v, 3 if i < 3 else 4) for i, v in enumerate(values)) + "]"


def set_entry(text: str, kind: str, name: str, values: tuple[float, ...],
              file: str = TABLE_FILE) -> str:
    """``text`` with entry ``name`` of ``kind`` set to ``values``, every other line unchanged.

    An existing one-line entry is replaced in place (its trailing comment kept); a new one is added
    after the last entry of its section (the section is added at the end when missing).
    """
    problem = name_problem(name, kind)
    if problem:
        raise ProgramError(problem, file, 1, 1)
    if len(values) != 6 or not all(np.isfinite(values)):
        raise ValueError(f"an entry needs six finite values, got {values!r}")
    table, errors = parse_table(text, file)
    if errors:
        raise ProgramErrors(errors)
    other = table.get("FRAME" if kind == "TOOL" else "TOOL", name)
    if other is not None:
        raise ProgramError(f"{other.name} is already a {other.kind.lower()} (line {other.line}): "
                           "a tool and a frame need different names", file, other.line, 1)
    entry = entry_line(name, values)
    lines = split_lines_keepends(text if text else _HEADER)
    newline = "\r\n" if "\r\n" in text else "\n"
    if lines and not lines[-1].endswith(("\n", "\r")):
        lines[-1] += newline
    root = yaml.compose("".join(lines), Loader=yaml.SafeLoader)
    section_name = "tools" if kind == "TOOL" else "frames"
    section = None
    if isinstance(root, yaml.MappingNode):
        section = next((v for k, v in root.value if k.value == section_name), None)
    old = table.get(kind, name)
    if old is not None:
        key, node = next((k, v) for k, v in section.value if k.value.upper() == name.upper())
        if node.start_mark.line == node.end_mark.line == key.start_mark.line:
            body = lines[old.line - 1].rstrip("\r\n")
            ending = lines[old.line - 1][len(body):]
            start = key.start_mark.column
            rest = body[node.end_mark.column:]
            lines[old.line - 1] = body[:start] + entry + rest + ending
            return "".join(lines)
        # a value over several lines: rewrite those lines as one
        first, last = old.line - 1, _last_line(node)
        indent = lines[first][:len(lines[first]) - len(lines[first].lstrip())]
        lines[first:last + 1] = [indent + entry + newline]
        return "".join(lines)
    if isinstance(section, yaml.MappingNode) and section.value and section.flow_style is False:
        last_key, last_value = section.value[-1]
        indent = " " * last_key.start_mark.column
        lines.insert(_last_line(last_value) + 1, indent + entry + newline)
        return "".join(lines)
    if section is not None:
        # an empty or flow-style section: write it out as a block with this entry
        key_line = next(k for k, v in root.value if k.value == section_name).start_mark.line
        entries = [entry_line(e.name, e.values) for e in table.section(kind).values()]
        head = lines[key_line].rstrip("\r\n")
        comment = head[head.find("#"):] if "#" in head and head.find("#") > 0 else ""
        block = [f"{section_name}:{'  ' + comment if comment else ''}{newline}"] + \
            [f"  {e}{newline}" for e in entries + [entry]]
        lines[key_line:max(_last_line(section), key_line) + 1] = block
        return "".join(lines)
    return "".join(lines) + f"{section_name}:{newline}  {entry}{newline}"


def _last_line(node) -> int:
    """0-based line of the last character of a node (a block collection's end mark lies at the
    next token, so look at its last item instead)."""
    if isinstance(node, yaml.ScalarNode) or getattr(node, "flow_style", False) or not node.value:
        mark = node.end_mark
        return mark.line if mark.column > 0 or isinstance(node, yaml.ScalarNode) and \
            mark.line == node.start_mark.line else mark.line - 1
    last = node.value[-1]
    return _last_line(last[1] if isinstance(last, tuple) else last)


def store(path: str | Path, kind: str, name: str, transform: np.ndarray) -> Entry:
    """Save ``transform`` (4, 4) [m] as the named tool or frame in the table file ``path``,
    atomically; returns the stored entry. Raises :class:`ProgramErrors` when the file has
    errors (it is then left alone: fix it first)."""
    path = Path(path)
    values = entry_values(transform)
    text = read_table_text(path) or ""
    new_text = set_entry(text, kind, name, values, str(path))
    table, errors = parse_table(new_text, str(path))
    if errors or table.get(kind, name) is None:
        raise ProgramErrors(errors or [ProgramError(f"could not store {kind.lower()} {name}",
                                                    str(path), 1, 1)])
    write_atomic(path, new_text)
    return table.get(kind, name)
