"""Cycle times of a program that CALLs another: each row names its own file (``file``), so a
CALLed program's lines are filed under it, not under the caller's numbers."""

import pytest

from controller.runtime.kernel.states import State

OUTER = """\
PROGRAM outer
  MOVJ P VJ=50% FINE
  CALL moves
  WAIT 0.1s
END

POINTS
  P = JOINT(20, 0, 0, 0, 30, 0)
"""


def test_a_called_programs_lines_are_rows_of_its_own_file(cabinet, op, programs):
    (programs / "outer.prg").write_text(OUTER)
    op.ready("T2")
    op.ok("load_program", program="outer")
    op.ok("run")
    op.wait_state(State.IDLE, 60.0)
    ct = cabinet.snapshot()["cycle_time"]
    rows = ct["per_line"]
    by_file = {}
    for row in rows:
        by_file.setdefault(row["file"], {})[row["line"]] = row["seconds"]
    assert set(by_file) == {"outer.prg", "moves.prg"}
    assert [r["file"] for r in rows] == sorted((r["file"] for r in rows), key=lambda f: f != "outer.prg")
    # the caller's own instructions: its MOVJ (line 2) and its WAIT 0.1s (line 4)
    assert set(by_file["outer.prg"]) == {2, 4}
    assert by_file["outer.prg"][4] == pytest.approx(0.1, abs=0.01)
    # the callee's, under its own numbers: MOVJ HOME, the two MOVLs, the WAIT 0.2s, MOVJ HOME
    assert {2, 3, 4, 6, 7} <= set(by_file["moves.prg"]) <= {2, 3, 4, 5, 6, 7}
    assert by_file["moves.prg"][6] == pytest.approx(0.2, abs=0.01)
    assert by_file["moves.prg"][2] > 0.1 and by_file["outer.prg"][2] > 0.1   # both MOVJs moved
    assert sum(r["seconds"] for r in rows) == pytest.approx(ct["last"], abs=0.05)
