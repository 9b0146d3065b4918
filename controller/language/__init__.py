"""Robot programs: text -> AST with source positions -> checked program -> interpreter.

Phases: :mod:`lexer`, :mod:`parser` (with :mod:`instructions`, :mod:`expressions` and
:mod:`table`; into :mod:`nodes`), :mod:`checker` (with :mod:`values` and :mod:`motion_checks`),
:mod:`interpreter` (with :mod:`evaluation` and :mod:`motion_requests`; yielding :mod:`actions`).
:mod:`files` reads, saves and teaches program files and finds the programs CALL uses
(and, through :mod:`cell_table`, the cell's named tools and frames in ``tools.yaml``);
:mod:`points` turns table values into poses; :mod:`units` converts the units programs are
written in. The language itself: LANGUAGE.md.
"""

from controller.errors import ProgramError, ProgramErrors
from controller.language.actions import IOState, Motion, SetOutput, WaitInput, WaitTime
from controller.language.checker import check_program
from controller.language.files import (ProgramLibrary, check_text, load, save, set_point_line,
                                       teach_point)
from controller.language.interpreter import Interpreter
from controller.language.nodes import Program
from controller.language.parser import parse, parse_program

__all__ = [
    "IOState", "Interpreter", "Motion", "Program", "ProgramError", "ProgramErrors",
    "ProgramLibrary", "SetOutput", "WaitInput", "WaitTime", "check_program", "check_text", "load",
    "parse", "parse_program", "save", "set_point_line", "teach_point",
]
