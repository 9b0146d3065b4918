"""LOAD(mass, cx, cy, cz): the payload through parser, checker and interpreter, errors with positions."""

import numpy as np
import pytest

from controller.errors import ProgramError
from controller.language import Interpreter, check_text, parse
from controller.language.interpreter import dry_run

POINTS = "END\nPOINTS\n  P = JOINT(0, 0, 0, 0, 30, 0)\n  Q = JOINT(10, 0, 0, 0, 30, 0)\n"


def moves(body: str, robot, folder=None):
    prog = parse(f"PROGRAM t\n{body}{POINTS}", "t.prg")
    return [a for a in dry_run(Interpreter(prog, robot, folder.lib if folder else None)) if hasattr(a, "payload")]


def test_moves_carry_the_last_load_in_si_units(robot):
    first, second, third = moves("  MOVJ P VJ=10%\n  LOAD(4, 10, -20, 60)\n  MOVJ Q VJ=10%\n"
                                 "  VAR m = 1.5\n  LOAD(m * 2, 0, 0, 0)\n  MOVJ P VJ=10%\n", robot)
    assert first.payload is None                 # no LOAD yet: the cabinet's active load applies
    assert second.payload.mass == pytest.approx(4.0)
    np.testing.assert_allclose(second.payload.cog, [0.010, -0.020, 0.060])
    assert third.payload.mass == pytest.approx(3.0)


def test_a_called_program_inherits_the_load_and_its_load_ends_with_it(robot, folder):
    folder.write("inner", "PROGRAM inner\n  MOVJ P VJ=50%\n  LOAD(1, 0, 0, 0)\n  MOVJ P VJ=50%\n"
                          "END\nPOINTS\n  P = JOINT(10, 0, 0, 0, 30, 0)\n")
    got = moves("  LOAD(4, 0, 0, 50)\n  CALL inner\n  MOVJ P VJ=10%\n", robot, folder)
    assert [m.payload.mass for m in got] == pytest.approx([4.0, 1.0, 4.0])


@pytest.mark.parametrize("line, message", [
    ("LOAD(-1, 0, 0, 0)", "t.prg:2:8: LOAD's mass is 0 to 100 kg, got -1"),
    ("LOAD(4, 0, 0, 3000)", "t.prg:2:11: LOAD's centre of gravity is 3000 mm from the flange; at most 2000 mm"),
    ("LOAD(DI[1], 0, 0, 0)", "t.prg:2:8: expected the payload's mass in kg, found a condition"),
])
def test_the_checker_names_the_bad_value_with_its_position(robot, line, message):
    _, errors = check_text(f"PROGRAM t\n  {line}\n{POINTS}", "t.prg", robot)
    assert [f"{e.file}:{e.line}:{e.column}: {e.message}" for e in errors] == [message]


@pytest.mark.parametrize("line, message, column", [
    ("LOAD 4, 0, 0, 0", "expected '(' after LOAD, as in LOAD(4, 0, 0, 60)", 8),
    ("LOAD(4, 0, 0)", "expected ',' between LOAD's four values", 15),
])
def test_a_malformed_load_is_a_syntax_error_at_its_place(line, message, column):
    with pytest.raises(ProgramError) as info:
        parse(f"PROGRAM t\n  {line}\nEND\n", "t.prg")
    assert message in info.value.message
    assert (info.value.line, info.value.column) == (2, column)


def test_a_computed_bad_load_stops_the_run_at_its_line(robot):
    prog = parse(f"PROGRAM t\n  VAR m = 0\n  m = m - 5\n  LOAD(m, 0, 0, 0)\n{POINTS}", "t.prg")
    interp = Interpreter(prog, robot)
    with pytest.raises(ProgramError, match="LOAD: payload mass must be 0 to 100 kg, got -5") as info:
        dry_run(interp)
    assert (info.value.line, info.value.column) == (4, 3)
