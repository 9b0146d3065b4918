"""SUPERVISION(p) / SUPERVISION(p1..p6): collision sensitivity per program section."""

import pytest

from controller.errors import ProgramError
from controller.language import Interpreter, check_text, parse
from controller.language.interpreter import dry_run

POINTS = "END\nPOINTS\n  P = JOINT(0, 0, 0, 0, 30, 0)\n  Q = JOINT(10, 0, 0, 0, 30, 0)\n"


def moves(body: str, robot, folder=None, start_line=None):
    prog = parse(f"PROGRAM t\n{body}{POINTS}", "t.prg")
    options = {} if start_line is None else {"start_line": start_line}
    return [a for a in dry_run(Interpreter(prog, robot, folder.lib if folder else None, **options))
            if hasattr(a, "supervision")]


def test_moves_carry_the_section_s_sensitivities(robot):
    got = moves("  MOVJ P VJ=10%\n  SUPERVISION(50)\n  MOVJ Q VJ=10%\n"
                "  SUPERVISION(100, 100, 80, 150, 150, 2 * 100)\n  MOVJ P VJ=10%\n", robot)
    assert [m.supervision for m in got] == [None, (50.0,) * 6, (100.0, 100.0, 80.0, 150.0, 150.0, 200.0)]


def test_a_called_program_inherits_the_setting_and_its_own_ends_with_it(robot, folder):
    folder.write("inner", "PROGRAM inner\n  MOVJ P VJ=50%\n  SUPERVISION(200)\n  MOVJ P VJ=50%\n"
                          "END\nPOINTS\n  P = JOINT(10, 0, 0, 0, 30, 0)\n")
    got = moves("  SUPERVISION(40)\n  CALL inner\n  MOVJ P VJ=10%\n", robot, folder)
    assert [m.supervision[0] for m in got] == [40.0, 200.0, 40.0]


def test_starting_inside_a_section_takes_its_setting(robot):
    got = moves("  SUPERVISION(60)\n  MOVJ P VJ=10%\n  MOVJ Q VJ=10%\n", robot, start_line=4)
    assert [m.supervision for m in got] == [(60.0,) * 6]


@pytest.mark.parametrize("line, message", [
    ("SUPERVISION(600)", "t.prg:2:15: SUPERVISION's sensitivity is 0 (off) to 500 %, got 600"),
    ("SUPERVISION(100, 100, 100, 100, -5, 100)", "t.prg:2:35: SUPERVISION's sensitivity is 0 (off) to 500 %, got -5"),
    ("SUPERVISION(DI[1])", "t.prg:2:15: expected a collision sensitivity in %, found a condition"),
    ("SUPERVISION(100) RETRACT=60mm", "t.prg:2:28: RETRACT= is 0mm (off) to 50mm back along the path, got 60mm"),
    ("SUPERVISION(100) RETRACT=5", "t.prg:2:28: RETRACT= needs a unit: write RETRACT=5mm"),
    ("SUPERVISION(100) RETRACT=5s", "t.prg:2:28: RETRACT= takes a length in mm, not s"),
])
def test_the_checker_names_the_bad_value_with_its_position(robot, line, message):
    _, errors = check_text(f"PROGRAM t\n  {line}\n{POINTS}", "t.prg", robot)
    assert [f"{e.file}:{e.line}:{e.column}: {e.message}" for e in errors] == [message]


@pytest.mark.parametrize("line, message", [
    ("SUPERVISION 50", "expected '(' after SUPERVISION"),
    ("SUPERVISION(50, 60)", "SUPERVISION takes one value or six, got 2"),
    ("SUPERVISION(1, 2, 3, 4, 5, 6, 7)", "expected ')' after SUPERVISION's values"),
])
def test_a_malformed_supervision_is_a_syntax_error(line, message):
    with pytest.raises(ProgramError) as info:
        parse(f"PROGRAM t\n  {line}\nEND\n", "t.prg")
    assert message in info.value.message
    assert info.value.line == 2


def test_a_computed_bad_value_stops_the_run_at_its_line(robot):
    prog = parse(f"PROGRAM t\n  VAR s = 100\n  s = s * 10\n  SUPERVISION(s)\n{POINTS}", "t.prg")
    with pytest.raises(ProgramError, match="SUPERVISION: axis 1's collision sensitivity must be a finite number, 0 \\(off\\) to 500 %, got 1000") as info:
        dry_run(Interpreter(prog, robot))
    assert (info.value.line, info.value.column) == (4, 3)


def test_retract_is_the_sections_and_a_called_program_s_own_ends_with_it(robot, folder):
    folder.write("inner", "PROGRAM inner\n  MOVJ P VJ=50%\n  SUPERVISION(100) RETRACT=20mm\n  MOVJ P VJ=50%\n"
                          "END\nPOINTS\n  P = JOINT(10, 0, 0, 0, 30, 0)\n")
    got = moves("  MOVJ P VJ=10%\n  SUPERVISION(80) RETRACT=(2*4)mm\n  CALL inner\n  MOVJ Q VJ=10%\n"
                "  SUPERVISION(80)\n  MOVJ P VJ=10%\n  SUPERVISION(80) RETRACT=0mm\n  MOVJ P VJ=10%\n", robot, folder)
    assert [m.retract for m in got] == [None, 0.008, 0.020, 0.008, None, 0.0]
    # RETRACT is no keyword: a point may still be named so
    _, errors = check_text("PROGRAM t\n  MOVJ RETRACT VJ=10%\nEND\nPOINTS\n  RETRACT = JOINT(0, 0, 0, 0, 30, 0)\n",
                           "t.prg", robot)
    assert errors == []


def test_a_malformed_retract_is_a_syntax_error():
    with pytest.raises(ProgramError) as info:
        parse("PROGRAM t\n  SUPERVISION(100) RETRACT 5mm\nEND\n", "t.prg")
    assert "expected '=' after RETRACT, as in SUPERVISION(100) RETRACT=5mm" in info.value.message
