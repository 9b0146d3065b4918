"""Checker: finds every mistake a program can be known to have before it runs.

- names: undefined points, tools, frames and variables; variables declared twice;
- types: numbers vs conditions (ON/OFF, DI[n], comparisons); I/O indices 1..16;
- units and options: each option of each motion with its unit (``V=`` mm/s, ``VJ=`` %, ``Z=``
  mm, ``ACC=`` %), required speeds, values in range;
- the robot: JOINT values within the joint limits, CART points reachable (in their CONF, with
  the TOOL and FRAME in effect where they are used), JOINT and CART values of a point agreeing;
- CALL targets that do not exist or have errors; code that can never run.

TOOL and FRAME are followed in the order of the text (what a person reads): a point used after
``FRAME TABLE`` is checked in that frame. Points computed at run time (``OFFS`` with variables)
are checked by the interpreter when it computes them.

Motion instructions (their points, options and reach) are checked in
:mod:`~controller.language.motion_checks`, expressions' types, units and constants in
:mod:`~controller.language.values`.
"""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Protocol

import numpy as np

from controller.errors import ProgramError
from controller.language import nodes as n
from controller.language.errorlog import ErrorLog, count
from controller.language.names import name_problem
from controller.language.motion_checks import MotionChecker
from controller.language.points import CONF_HELP, CONF_RE, Reach
from controller.language.syntax import KEYWORDS
from controller.robot.dynamics import MAX_PAYLOAD_MASS, MAX_PAYLOAD_OFFSET
from controller.robot.sensitivity import MAX_RETRACT, MAX_SENSITIVITY
from controller.language.values import BOOL, NUM, ValueChecker



class Library(Protocol):
    """What the checker needs to know about the other programs (for CALL)."""

    def exists(self, name: str) -> bool: ...
    def errors_of(self, name: str) -> list[ProgramError]: ...
    def describe(self, name: str) -> str: ...
    def cell_table(self) -> tuple: ...      # (CellTable, [ProgramError]): named tools, frames


class Checker(ValueChecker, MotionChecker):
    """Checks one parsed program: :meth:`check` returns every error in line order."""

    def __init__(self, program: n.Program, robot=None, library: Library | None = None):
        self.p = program
        self.robot = robot
        self.library = library
        self.reach = Reach(robot) if robot is not None else None
        self.errors = ErrorLog()
        self.vars: dict[str, int] = {}
        self.tool: str = "TOOL0"
        self.frame: str = "WORLD"
        self._checked_uses: set[tuple[str, str, str]] = set()
        self._reported: set[tuple[int, str]] = set()
        self._pending_fk: dict[str, list] = {}
        self._pending_ik: dict[str, list] = {}
        self._transforms: dict[str, np.ndarray | None] = {}
        self._cell: tuple | None = None
        self._lower = np.degrees(robot.limits.lower) if robot is not None else None
        self._upper = np.degrees(robot.limits.upper) if robot is not None else None

    # --- reporting -------------------------------------------------------------------------

    def error(self, message: str, line: int, column: int) -> None:
        lines = self.p.lines
        source = lines[line - 1] if 1 <= line <= len(lines) else ""
        column = max(1, min(column, len(source) + 1))
        self.errors.append(ProgramError(message, self.p.file, line, column, source))

    def at(self, node: n.Node, message: str) -> None:
        self.error(message, node.line, node.column)

    # --- entry -----------------------------------------------------------------------------

    def check(self) -> list[ProgramError]:
        self.check_name()
        for pdef in self.p.points.values():
            self.check_point(pdef)
        self.block(self.p.body)
        if self.reach is not None:
            self.flush_reach()
        return self.errors.report()

    def check_name(self) -> None:
        problem = name_problem(self.p.text, "program") if self.p.text else None
        if problem is not None:
            self.error(problem, self.p.line, self.p.column)
        stem = Path(self.p.file).stem if self.p.file.lower().endswith(".prg") else None
        if stem and self.p.name and stem.upper() != self.p.name:
            self.error(f"PROGRAM {self.p.text} does not match the file name "
                       f"{Path(self.p.file).name}: "
                       f"CALL finds a program by its file, so name it PROGRAM {stem}",
                       self.p.line, self.p.column)

    # --- point table -----------------------------------------------------------------------

    def check_point(self, pdef: n.PointDef) -> None:
        if pdef.name in KEYWORDS:
            self.at(pdef, f"{pdef.text} is a keyword and cannot name a point")
        elif (problem := name_problem(pdef.text, pdef.kind.lower()
                                      if pdef.kind in ("TOOL", "FRAME") else "point")):
            self.at(pdef, problem)
        if pdef.conf is not None and not CONF_RE.match(pdef.conf):
            self.error(f"CONF={pdef.conf}: write {CONF_HELP}", *pdef.conf_pos)
        if pdef.joint is not None and self.robot is not None:
            for j, value in enumerate(pdef.joint):
                if not self._lower[j] - 1e-9 <= value <= self._upper[j] + 1e-9:
                    self.error(f"{pdef.text}: J{j + 1} = {value:g} deg is outside its limits "
                               f"{self._lower[j]:g} .. {self._upper[j]:g} deg", *pdef.joint_pos)
                    break

    # --- statements ------------------------------------------------------------------------

    def block(self, body: list[n.Statement]) -> None:
        endless: n.Node | None = None
        for stmt in body:
            if endless is not None:
                kind = "LOOP" if isinstance(endless, n.Loop) else "WHILE"
                self.at(stmt, f"unreachable instruction: the {kind} at line {endless.line} "
                              "repeats for ever")
                return
            getattr(self, "stmt_" + type(stmt).__name__)(stmt)
            if isinstance(stmt, n.Loop) and stmt.count is None:
                endless = stmt
            elif isinstance(stmt, n.While) and isinstance(stmt.condition, n.Bool) \
                    and stmt.condition.value:
                endless = stmt

    def cell(self) -> tuple:
        """The cell's named tools and frames from the library, and the problems of its file."""
        if self._cell is None:
            self._cell = self.library.cell_table() if self.library is not None else (None, [])
        return self._cell

    def stmt_SetOutput(self, s: n.SetOutput) -> None:
        self.io_index(s.index, "DO")
        self.expect(s.value, BOOL, "ON or OFF")

    def stmt_WaitTime(self, s: n.WaitTime) -> None:
        value = self.quantity(s.duration, "time", "WAIT")
        if value is not None and value < 0:
            self.at(s.duration, "WAIT cannot wait a negative time")

    def stmt_WaitUntil(self, s: n.WaitUntil) -> None:
        kind = self.expr(s.condition)
        if kind == NUM:
            self.at(s.condition, "WAIT needs a condition such as DI[1]=ON, or a time with its "
                                 "unit such as WAIT 0.5s")
        if s.timeout is not None:
            value = self.quantity(s.timeout, "time", "TIMEOUT=")
            if value is not None and value <= 0:
                self.at(s.timeout, "TIMEOUT= must be more than 0s")

    def stmt_Speed(self, s: n.Speed) -> None:
        value = self.quantity(s.percent, "percent", "SPEED")
        if value is not None and not 0 < value <= 100:
            self.at(s.percent, f"SPEED is a percentage above 0% and at most 100%, got {value:g}%")

    def stmt_Load(self, s: n.Load) -> None:
        for e, what in zip([s.mass, *s.cog], ("the payload's mass in kg", "x in mm", "y in mm", "z in mm")):
            self.expect(e, NUM, what)
        mass = self.const(s.mass)
        if mass is not None and not 0 <= mass <= MAX_PAYLOAD_MASS:
            self.at(s.mass, f"LOAD's mass is 0 to {MAX_PAYLOAD_MASS:g} kg, got {mass:g}")
        cog = [self.const(e) for e in s.cog]
        if None not in cog and np.linalg.norm(cog) > MAX_PAYLOAD_OFFSET * 1e3:
            self.at(s.cog[0], f"LOAD's centre of gravity is {np.linalg.norm(cog):.0f} mm from the flange; "
                              f"at most {MAX_PAYLOAD_OFFSET * 1e3:.0f} mm")

    def stmt_Supervision(self, s: n.Supervision) -> None:
        for e in s.percent:
            self.expect(e, NUM, "a collision sensitivity in %")
            value = self.const(e)
            if value is not None and not 0 <= value <= MAX_SENSITIVITY:
                self.at(e, f"SUPERVISION's sensitivity is 0 (off) to {MAX_SENSITIVITY:g} %, got {value:g}")
        if s.retract is not None:
            value = self.quantity(s.retract, "length", "RETRACT=")      # (mm)
            if value is not None and not 0 <= value <= MAX_RETRACT * 1e3:
                self.at(s.retract, f"RETRACT= is 0mm (off) to {MAX_RETRACT * 1e3:g}mm back along the path, "
                                   f"got {value:g}mm")

    def select(self, s: n.Node, kind: str, default: str) -> bool:
        if s.name == default:
            return True
        pdef = self.p.points.get(s.name)
        if pdef is None:
            table, problems = self.cell()
            if table is not None and table.get(kind, s.name) is not None:
                return True
            self.at(s, unknown_name(s.text, kind, default, table, problems))
            return False
        if pdef.kind != kind and pdef.kind != "BROKEN":
            self.at(s, f"{s.text} is not a {kind.lower()}: define it as {s.text} = {kind}(...)")
            return False
        return True

    def stmt_SelectTool(self, s: n.SelectTool) -> None:
        if self.select(s, "TOOL", "TOOL0"):
            self.tool = s.name

    def stmt_SelectFrame(self, s: n.SelectFrame) -> None:
        if self.select(s, "FRAME", "WORLD"):
            self.frame = s.name

    def declare(self, node: n.Node, name: str, text: str) -> None:
        if (problem := name_problem(text, "variable")) is not None:
            self.at(node, problem)
        if name in self.p.points:
            self.at(node, f"{text} is already a point; a variable needs another name")
        self.vars.setdefault(name, node.line)

    def stmt_VarDecl(self, s: n.VarDecl) -> None:
        self.expect(s.value, NUM, "a number")
        if s.name in self.vars:
            self.at(s, f"variable {s.text} is declared twice (first at line {self.vars[s.name]})")
            return
        self.declare(s, s.name, s.text)

    def stmt_Assign(self, s: n.Assign) -> None:
        if s.name not in self.vars:
            if s.name in self.p.points:
                self.at(s, f"{s.text} is a point: points are taught or edited in the POINTS "
                           "table, not assigned")
            elif (s.line, s.name) not in self._reported:
                self._reported.add((s.line, s.name))
                self.at(s, f"undefined variable '{s.text}': declare it first with "
                           f"VAR {s.text} = 0")
        self.expect(s.value, NUM, "a number")

    def stmt_If(self, s: n.If) -> None:
        self.expect(s.condition, BOOL, "a condition")
        self.block(s.then)
        self.block(s.orelse)

    def stmt_While(self, s: n.While) -> None:
        self.expect(s.condition, BOOL, "a condition")
        self.block(s.body)

    def stmt_For(self, s: n.For) -> None:
        for e in (s.start, s.stop) + ((s.step,) if s.step is not None else ()):
            self.expect(e, NUM, "a number")
        if s.step is not None and self.const(s.step) == 0:
            self.at(s.step, "STEP 0 never reaches the end of the FOR")
        if s.var not in self.vars:
            self.declare(s, s.var, s.text)
        self.block(s.body)

    def stmt_Loop(self, s: n.Loop) -> None:
        if s.count is not None:
            self.expect(s.count, NUM, "a number of repetitions")
            c = self.const(s.count)
            if c is not None and (c < 0 or c != int(c)):
                self.at(s.count, f"LOOP repeats a whole number of times (0 or more), got {c:g}")
        self.block(s.body)

    def stmt_Call(self, s: n.Call) -> None:
        if (problem := name_problem(s.text, "program")) is not None:
            self.at(s, f"CALL {s.text[:40]}: {problem}")
            return
        if self.library is None:
            return
        if not self.library.exists(s.name):
            self.at(s, f"CALL {s.text}: no program {self.library.describe(s.name)}")
            return
        if s.name == self.p.name:
            return
        errs = self.library.errors_of(s.name)
        if errs:
            total = count(errs)
            self.at(s, f"CALL {s.text}: {Path(errs[0].file).name} has {total} error"
                       f"{'s' if total > 1 else ''} (first: {errs[0].location}: "
                       f"{errs[0].message})")


def unknown_name(text: str, kind: str, default: str, table, problems: list) -> str:
    """The message for a TOOL or FRAME name defined nowhere: which names exist, how to add one."""
    what = kind.lower()
    add = f"define it in the POINTS table, as in {text} = {kind}(x, y, z, rx, ry, rz)"
    if table is None:
        return f"undefined {what} '{text}': {add}, or use {default}"
    names = table.names(kind)
    known, none = "", ""
    if problems:
        first = problems[0]
        known = (f"{Path(table.file).name} has {len(problems)} error"
                 f"{'s' if len(problems) > 1 else ''} (first: {first.location}: "
                 f"{first.message}); ")
    elif names:
        guess = difflib.get_close_matches(text.upper(), [m.upper() for m in names], n=1)
        hint = next((f"did you mean {m}? " for m in names if guess and m.upper() == guess[0]), "")
        known = f"{hint}the cell's {what}s are {', '.join(names)}; "
    else:
        none = " (none yet)"
    return (f"undefined {what} '{text}': {known}{add}, add it to the cell's {what}s in "
            f"{table.file}{none}, or use {default}")


def check_program(program: n.Program, robot=None, library: Library | None = None
                  ) -> list[ProgramError]:
    """Every checker error of a parsed program, in line order."""
    return Checker(program, robot, library).check()
