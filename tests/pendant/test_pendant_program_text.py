"""Editor helpers: point table, where inserted motions go, next point names, highlighting."""

from pendant.screens.jog import next_point_name
from pendant.screens.program import insertion_row, new_program_text, point_rows
from pendant.widgets.program_editor import CheckError, lex_line

TEXT = """; demo
PROGRAM demo
  MOVJ P1 VJ=20%
END

POINTS
  P1 = CART(420, 100, 715, 0, 0, 0) JOINT(-166.61, 29.83, 129.9, 0, 20.27, -103.39)
  P7 = JOINT(0, 0, 0, 0, 30, 0)
"""


def test_point_table_lists_the_points_section():
    assert point_rows(TEXT) == [("P1", "CART", "420, 100, 715, 0, 0, 0"), ("P7", "JOINT", "0, 0, 0, 0, 30, 0")]


def test_next_point_after_the_highest():
    assert next_point_name(TEXT) == "P8"
    assert next_point_name("") == "P1"


def test_insertion_goes_into_the_program_body():
    lines = TEXT.splitlines()
    assert insertion_row(lines, 2) == 3  # below the cursor's MOVJ
    assert insertion_row(lines, 0) == 3  # cursor above PROGRAM: before END
    assert insertion_row(lines, 6) == 3  # cursor in POINTS: before END
    assert insertion_row(new_program_text("x").splitlines(), 0) == 2


def test_highlighting_names_keywords_numbers_comments():
    kinds = {TEXT.splitlines()[2][s:e]: k for s, e, k in lex_line(TEXT.splitlines()[2])}
    assert kinds["MOVJ"] == "keyword" and kinds["P1"] == "variable" and kinds["VJ"] == "type" and kinds["20%"] == "number"
    assert list(lex_line("  WAIT 0.5s ; done"))[-1][2] == "comment"


def test_error_caret_points_at_the_column():
    err = CheckError.from_dict({"line": 3, "column": 8, "message": "unknown point 'P9'", "source_line": "  MOVJ P9"})
    assert err.caret().splitlines() == ["3:8: unknown point 'P9'", "      MOVJ P9", "           ^"]
