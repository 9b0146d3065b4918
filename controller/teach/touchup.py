"""Touch-up ("modify position"): store the robot's pose into the point of the motion under the
cursor, changing exactly that point's line of the POINTS table.

The pendant's program screen has a cursor on a line; on a motion instruction (MOVJ, MOVL, MOVC,
MOVS) the point it moves to is the one to touch up (for MOVC and MOVS, the point under the
cursor's column). The point is stored with the TOOL and FRAME in effect at that line, followed
in the order of the text as the checker does, so its CART reads in the frame the instruction
uses; its JOINT values are the robot's, exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller.errors import ProgramError
from controller.language import nodes as n
from controller.language.files import set_point_line, taught_line
from controller.language.parser import parse_program
from controller.language.points import Reach, cart_to_matrix


@dataclass(frozen=True)
class TouchUpTarget:
    """The point a touch-up at one line changes, and the TOOL and FRAME in effect there
    (upper-case names; TOOL0 and WORLD are the built-in ones)."""

    point: str
    line: int
    tool: str
    frame: str


def touch_up_target(program: n.Program, line: int, column: int | None = None) -> TouchUpTarget:
    """The point the motion at ``line`` (1-based) moves to; ``column`` (1-based) picks one of
    several (MOVC, MOVS). Raises :class:`ProgramError` at the line when there is none."""
    found = _find(program.body, line, ["TOOL0", "WORLD"])
    source = program.lines[line - 1] if 1 <= line <= len(program.lines) else ""
    where = (program.file, line, max(1, column or 1), source)
    if found is None:
        raise ProgramError(f"line {line} is no motion instruction: put the cursor on a MOVJ, "
                           "MOVL, MOVC or MOVS line to touch up its point", *where)
    move, tool, frame = found
    targets = move.targets
    if len(targets) > 1:
        if column is None:
            raise ProgramError(f"{move.kind} moves to {len(targets)} points: put the cursor on "
                               "the one to touch up", *where)
        before = [t for t in targets if t.column <= column]
        targets = [before[-1] if before else targets[0]]
    target = targets[0]
    if isinstance(target, n.Offset):
        raise ProgramError(f"the target is OFFS({target.point.text}, ...): touch up "
                           f"{target.point.text} where a motion goes to it without an offset, "
                           "or edit the offsets", program.file, line, target.column, source)
    pdef = program.points.get(target.name)
    if pdef is not None and pdef.kind in ("TOOL", "FRAME"):
        raise ProgramError(f"{target.text} is a {pdef.kind.lower()}, not a point", program.file,
                           line, target.column, source)
    return TouchUpTarget(pdef.text if pdef is not None else target.text, line, tool, frame)


def motion_at(program: n.Program, line: int) -> n.Move | None:
    """The motion instruction (Move node) at ``line`` (1-based), inside blocks too, or None."""
    found = _find(program.body, line, ["TOOL0", "WORLD"])
    return found[0] if found is not None else None


def _find(body: list[n.Statement], line: int, state: list[str]):
    """The Move at ``line`` with the TOOL and FRAME in effect (text order), or None."""
    for stmt in body:
        if isinstance(stmt, n.SelectTool):
            state[0] = stmt.name
        elif isinstance(stmt, n.SelectFrame):
            state[1] = stmt.name
        elif isinstance(stmt, n.Move) and stmt.line == line:
            return stmt, state[0], state[1]
        for inner in _bodies(stmt):
            found = _find(inner, line, state)
            if found is not None:
                return found
    return None


def _bodies(stmt: n.Statement) -> list[list[n.Statement]]:
    if isinstance(stmt, n.If):
        return [stmt.then, stmt.orelse]
    if isinstance(stmt, (n.While, n.For, n.Loop)):
        return [stmt.body]
    return []


def named_transform(program: n.Program, name: str, kind: str, library) -> np.ndarray | None:
    """The (4, 4) of a TOOL or FRAME name in a program (POINTS first, then the cell's table)."""
    if name == ("TOOL0" if kind == "TOOL" else "WORLD"):
        return None
    pdef = program.points.get(name)
    if pdef is not None and pdef.kind == kind and pdef.cart is not None:
        return cart_to_matrix(pdef.cart)
    table = library.cell_table()[0] if library is not None else None
    matrix = table.transform(kind, name) if table is not None else None
    if matrix is None:
        raise ProgramError(f"{kind} {name} is defined nowhere: the program must check clean "
                           "before a touch-up", program.file, 1, 1)
    return matrix


def touch_up(text: str, file: str, line: int, column: int | None, q: np.ndarray, robot,
             library=None) -> tuple[str, str]:
    """``text`` with the point of the motion at ``line`` set to joints ``q`` (6,) [rad].

    Returns the new text (every byte but that point's line unchanged; a point not in the table
    yet is added after its last entry) and the new entry. The CART is written in the FRAME and
    for the TOOL in effect at ``line`` (named ones from ``library.cell_table()``).
    """
    q = np.asarray(q, dtype=float)
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise ValueError(f"q must be six finite joint values (6,) [rad], got shape {q.shape}")
    program, _ = parse_program(text, file)
    target = touch_up_target(program, line, column)
    tool = named_transform(program, target.tool, "TOOL", library)
    world2frame = named_transform(program, target.frame, "FRAME", library)
    pdef = program.points.get(target.point.upper())
    if pdef is not None and _stands_at(pdef, q, robot, world2frame, tool):
        return text, program.lines[pdef.line - 1].strip()      # nothing to change: not a byte
    entry = taught_line(target.point, q, robot, world2frame, tool)
    return set_point_line(text, target.point, entry, file), entry


#: How close the robot must be to a taught point for a touch-up to leave it as written: far
#: below what the drives resolve, far above the rounding of a CART written to 1e-5 mm / deg.
SAME_POSITION = 1e-6      # m
SAME_ANGLE = 1e-6         # rad


def _stands_at(pdef: n.PointDef, q: np.ndarray, robot, world2frame, tool) -> bool:
    """Whether joints ``q`` (6,) [rad] are already the point ``pdef`` means (its JOINT values
    where it has them, else its CART in the frame for the tool, in its CONF where it names one),
    so that a touch-up right after moving there rewrites nothing."""
    if pdef.joint is not None:
        return bool(np.max(np.abs(q - np.radians(pdef.joint))) <= SAME_ANGLE)
    if pdef.cart is None:
        return False
    world2tcp = robot.fk(q, tool=tool)
    frame2tcp = world2tcp if world2frame is None else np.linalg.inv(world2frame) @ world2tcp
    frame2point = cart_to_matrix(pdef.cart)
    cos = (np.trace(frame2tcp[:3, :3].T @ frame2point[:3, :3]) - 1.0) / 2.0
    if np.linalg.norm(frame2tcp[:3, 3] - frame2point[:3, 3]) > SAME_POSITION or \
            np.arccos(np.clip(cos, -1.0, 1.0)) > SAME_ANGLE:
        return False
    return pdef.conf is None or pdef.conf.upper() == Reach(robot).configuration_of(q).upper()
