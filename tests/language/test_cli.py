"""``controller check`` and ``controller plan`` as a user runs them."""

from pathlib import Path

import numpy as np

from controller.cli import main

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


def test_check_clean_programs_exits_zero(capsys):
    assert main(["check", *map(str, sorted(PROGRAMS.glob("*.prg")))]) == 0
    out = capsys.readouterr().out
    assert out.count(": ok") == len(list(PROGRAMS.glob("*.prg")))
    assert main(["check", str(PROGRAMS)]) == 0                 # a folder: every program in it
    assert capsys.readouterr().out == out


def test_check_prints_compiler_style_errors_and_exits_non_zero(tmp_path, capsys):
    bad = tmp_path / "bad.prg"
    bad.write_text("PROGRAM bad\n  MOVL P1 V=100\n  MOVEJ P2\nEND\n")
    good = tmp_path / "good.prg"
    good.write_text("PROGRAM good\n  WAIT 1s\nEND\n")
    assert main(["check", str(good), str(bad)]) == 1
    captured = capsys.readouterr()
    assert f"{good}: ok" in captured.out
    assert captured.err.splitlines() == [
        f"{bad}:2:8: undefined point 'P1': define it in the POINTS table, as in "
        "P1 = CART(x, y, z, rx, ry, rz)",
        "      MOVL P1 V=100",
        "           ^",
        f"{bad}:2:13: V= needs a unit: write V=100mm/s",
        "      MOVL P1 V=100",
        "                ^",
        f"{bad}:3:3: unknown instruction 'MOVEJ': did you mean MOVJ?",
        "      MOVEJ P2",
        "      ^",
        f"{bad}: 3 errors",
    ]


def test_check_a_missing_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nope.prg")]) == 1
    assert "nope.prg:1:1: no such program file" in capsys.readouterr().err


def test_plan_writes_the_trajectory(tmp_path, capsys):
    out = tmp_path / "traj.txt"
    assert main(["plan", str(PROGRAMS / "lemniscate.prg"), "--out", str(out)]) == 0
    assert "2 motions planned" in capsys.readouterr().out
    data = np.loadtxt(out)
    assert data.shape[1] == 14 and data[-1, 0] > 5.0        # t, q1..q6, pose, line
    assert set(np.unique(data[:, -1])) <= {0, 6, 7}


def test_plan_refuses_a_program_with_errors(tmp_path, capsys):
    bad = tmp_path / "bad.prg"
    bad.write_text("PROGRAM bad\n  MOVL P1 V=100mm/s\nEND\n")
    assert main(["plan", str(bad), "--out", str(tmp_path / "t.txt")]) == 1
    assert "bad.prg:2:8: undefined point 'P1'" in capsys.readouterr().err
    assert not (tmp_path / "t.txt").exists()


def test_plan_takes_input_states_for_if_and_while(tmp_path, capsys):
    prog = tmp_path / "branch.prg"
    prog.write_text("PROGRAM branch\n  IF DI[4] THEN\n    MOVJ A VJ=50%\n  ELSE\n"
                    "    MOVJ B VJ=50%\n    MOVJ A VJ=50%\n  ENDIF\nEND\nPOINTS\n"
                    "  A = JOINT(10, 0, 0, 0, 30, 0)\n  B = JOINT(-10, 0, 0, 0, 30, 0)\n")
    out = tmp_path / "t.txt"
    assert main(["plan", str(prog), "--out", str(out), "--input", "4=ON"]) == 0
    assert "1 motion planned" in capsys.readouterr().out
    assert main(["plan", str(prog), "--out", str(out)]) == 0
    assert "2 motions planned" in capsys.readouterr().out


def test_plan_of_a_program_with_a_duplicated_move_plans_it(tmp_path, capsys):
    """Issue 12, item 9: a duplicated ``MOVJ ABOVE VJ=40% Z=20mm`` (a move to where the robot
    already is) checks clean, so it plans; it used to end in an IndexError traceback."""
    for p in PROGRAMS.glob("*.prg"):
        (tmp_path / p.name).write_bytes(p.read_bytes())
    path = tmp_path / "palletise.prg"
    text = path.read_text()
    line = "  MOVJ ABOVE VJ=40% Z=20mm\n"
    assert line in text
    path.write_text(text.replace(line, line * 2))
    assert main(["plan", str(path), "--out", str(tmp_path / "p.txt")]) == 0
    captured = capsys.readouterr()
    assert "39 motions planned" in captured.out and captured.err == ""
    assert (tmp_path / "p.txt").stat().st_size > 0
