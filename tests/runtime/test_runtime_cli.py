"""``controller run``: the lemniscate end to end through six emulated drives, and failures."""

from pathlib import Path

import numpy as np
import pytest

from controller.cli import main
from controller.runtime.service.summary import path_deviation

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
    for override in ("0", "500"):   # a command line that cannot work: exit code 2 (README)
        assert main(["run", str(ROOT / "programs" / "lemniscate.prg"), "--override", override]) == 2
        assert "use 1 to 100" in capsys.readouterr().err


def test_path_deviation_of_points_on_and_off_a_polyline():
    path = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0]], dtype=float)
    pts = np.array([[0.5, 0, 0], [1, 0.5, 0], [0.5, 0.1, 0], [2, 1, 0]])
    np.testing.assert_allclose(path_deviation(pts, path), [0, 0, 0.1, 1.0], atol=1e-12)
    with pytest.raises(ValueError, match=r"\(M, 3\)"):
        path_deviation(np.zeros((2, 2)), path)


def _deviation_and_end(text: str) -> tuple[float, float]:
    deviation = float(text.split("path deviation")[1].split(":")[1].split("mm")[0])
    end = float(text.split("end point")[1].split("mm")[0])
    return deviation, end


@pytest.mark.parametrize("program", ["lemniscate", "pick_place", "palletise", "cell"])
def test_every_shipped_program_runs_to_its_end_unattended_with_the_shipped_cell_file(program, capsys):
    code = main(["run", str(ROOT / "programs" / f"{program}.prg")])
    captured = capsys.readouterr()
    assert code == 0, captured.out + captured.err
    assert f"{program}: done" in captured.out and "alarms           none" in captured.out
    assert "cell.yaml (drives DI[1], DI[2], DI[3])" in captured.out
    deviation, end = _deviation_and_end(captured.out)
    assert deviation < 0.1 and end < 0.1          # mm, TOOL programs included


def test_pick_place_serves_all_three_parts_with_the_cell_file(tmp_path, capsys):
    out = tmp_path / "pp.csv"
    assert main(["run", str(ROOT / "programs" / "pick_place.prg"), "--out", str(out)]) == 0
    capsys.readouterr()
    lines = np.loadtxt(out, delimiter=",", skiprows=1, usecols=-2, dtype=int)
    # MOVL PICK is line 19: planned once per part (no TIMEDOUT branch taken)
    assert len(np.flatnonzero(np.diff((lines == 19).astype(int)) == 1)) == 3


def test_the_deviation_is_measured_with_the_programs_tool(tmp_path, capsys):
    prg = tmp_path / "tcp100.prg"
    prg.write_text("PROGRAM tcp100\n  TOOL T100\n  MOVJ A VJ=30% FINE\n  MOVL B V=200mm/s FINE\nEND\n\n"
                   "POINTS\n  T100 = TOOL(0, 0, 100, 0, 0, 0)\n  A = CART(400, 0, 400, 180, 0, 0)\n"
                   "  B = CART(400, 150, 400, 180, 0, 0)\n")
    code = main(["run", str(prg)])
    text = capsys.readouterr().out
    assert code == 0, text
    deviation, end = _deviation_and_end(text)
    assert deviation < 0.1 and end < 0.1          # it was 100 mm: the tool left out


def test_a_wait_nobody_answers_times_out_naming_file_line_and_input(capsys):
    code = main(["run", str(ROOT / "programs" / "palletise.prg"), "--no-cell", "--timeout", "3"])
    captured = capsys.readouterr()
    assert code == 1 and "palletise: timeout" in captured.out
    assert captured.err.strip().splitlines()[-1].endswith(
        "palletise.prg:17: still waiting for DI[3]=ON after 3 s: nothing sets that input; give "
        "--input 3=ON, a rule in the cell file (--cell), or a TIMEOUT= on the WAIT")


def test_run_takes_fixed_inputs(tmp_path, capsys):
    prg = tmp_path / "gate.prg"
    prg.write_text("PROGRAM gate\n  WAIT DI[7]=ON\n  MOVJ A VJ=50% FINE\nEND\n\nPOINTS\n"
                   "  A = JOINT(5, 0, 0, 0, 30, 0)\n")
    assert main(["run", str(prg), "--input", "7=ON", "--timeout", "20"]) == 0
    assert "gate: done" in capsys.readouterr().out


@pytest.mark.slow
def test_run_on_the_realtime_clock_reads_the_kernels_recording(capsys):
    code = main(["run", str(ROOT / "programs" / "lemniscate.prg"), "--realtime"])
    captured = capsys.readouterr()
    assert code == 0, captured.out + captured.err
    assert "lemniscate: done" in captured.out
    deviation, end = _deviation_and_end(captured.out)
    assert deviation < 0.1 and end < 0.1
