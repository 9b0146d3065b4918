"""``controller run``: the lemniscate end to end through six emulated drives, and failures."""

from pathlib import Path

import numpy as np
import pytest

from controller.cli import main
from controller.runtime.summary import path_deviation

ROOT = Path(__file__).resolve().parents[2]


def test_lemniscate_runs_in_lockstep_within_1_mm_and_ends_at_its_last_point(tmp_path, capsys):
    out = tmp_path / "traj.txt"
    code = main(["run", str(ROOT / "programs" / "lemniscate.prg"), "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "lemniscate: done" in text and "alarms           none" in text
    deviation = float(text.split("path deviation")[1].split(":")[1].split("mm")[0])
    end = float(text.split("end point")[1].split("mm")[0])
    assert deviation < 1.0 and end < 0.1
    fe = [float(x) for x in text.split("max per axis (deg):")[1].splitlines()[0].split()[1::2]]
    assert len(fe) == 6 and max(fe) < 1.0
    rows = np.loadtxt(out, comments="#")
    assert rows.shape[1] == 14 and rows[-1, 0] > 5.0
    # the file's last point is P9 = P1 (420, 100, 715) and the program ends there
    np.testing.assert_allclose(rows[-1, 7:10], [420, 100, 715], atol=0.01)


def test_a_faulting_program_exits_non_zero(tmp_path, capsys):
    prg = tmp_path / "bad.prg"
    prg.write_text("PROGRAM bad\n  MOVJ A VJ=50% FINE\n  WAIT DI[1]=ON\nEND\n\nPOINTS\n"
                   "  A = JOINT(0, 0, 0, 0, 30, 0)\n")
    code = main(["run", str(prg), "--timeout", "1"])
    captured = capsys.readouterr()
    assert code == 1 and "timeout" in captured.out and "did not end cleanly" in captured.err


def test_bad_arguments_say_what_to_do(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nothing.prg")]) == 1
    assert "no such program file" in capsys.readouterr().err
    assert main(["run", str(ROOT / "programs" / "lemniscate.prg"), "--override", "0"]) == 1
    assert "use 1 to 100" in capsys.readouterr().err


def test_path_deviation_of_points_on_and_off_a_polyline():
    path = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0]], dtype=float)
    pts = np.array([[0.5, 0, 0], [1, 0.5, 0], [0.5, 0.1, 0], [2, 1, 0]])
    np.testing.assert_allclose(path_deviation(pts, path), [0, 0, 0.1, 1.0], atol=1e-12)
    with pytest.raises(ValueError, match=r"\(M, 3\)"):
        path_deviation(np.zeros((2, 2)), path)
