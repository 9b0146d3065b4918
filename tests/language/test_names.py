"""Names (issue 12, item 4): one pattern, matched whole, with a length limit, for programs and
points; a name with a trailing newline or of 254 characters is refused with a clear message."""

from __future__ import annotations

import numpy as np
import pytest

from controller.errors import ProgramError
from controller.language import check_text, teach_point
from controller.language.limits import MAX_NAME_CHARS

TEXT = "PROGRAM odd\n  MOVJ P1 VJ=10%\nEND\nPOINTS\n  P1 = JOINT(0, 0, 0, 0, 30, 0)\n"


@pytest.mark.parametrize("name", ["P1\n", "P1\r\n", " P1", "P 1", "1P", "P-1", "../P1", "",
                                  "P\u00e91", "MOVL", "end", "x" * (MAX_NAME_CHARS + 1),
                                  "x" * 254])
def test_teaching_a_point_under_a_bad_name_is_refused_and_the_file_unchanged(
        robot, tmp_path, name):
    path = tmp_path / "odd.prg"
    path.write_text(TEXT)
    with pytest.raises(ProgramError, match="cannot name a point") as info:
        teach_point(path, name, np.radians([10, 0, 0, 0, 30, 0]), robot)
    assert path.read_text() == TEXT
    assert (info.value.file, info.value.line, info.value.column) == (str(path), 1, 1)
    assert len(str(info.value)) < 300            # a 254-character name is not quoted whole


@pytest.mark.parametrize("name", ["P2", "_p", "a" * MAX_NAME_CHARS, "Pick_Up_3"])
def test_good_names_are_taught_and_the_program_stays_clean(robot, tmp_path, name):
    path = tmp_path / "odd.prg"
    path.write_text(TEXT)
    teach_point(path, name, np.radians([10, 0, 0, 0, 30, 0]), robot)
    _, errors = check_text(path.read_text(), str(path), robot)
    assert errors == []


def test_check_name_says_what_kind_of_name_and_what_is_allowed():
    from controller.language.names import check_name

    assert check_name("pick_place", "program") == "pick_place"
    with pytest.raises(ProgramError) as info:
        check_name("evil\n", "program")
    assert info.value.message == ("'evil\\n' cannot name a program: use letters, digits and _, "
                                  "starting with a letter or _ (no spaces, line breaks, dots or "
                                  "folders)")
    with pytest.raises(ProgramError) as info:
        check_name("p" * 254, "program")
    assert info.value.message == ("'" + "p" * 40 + "'... cannot name a program: it has 254 "
                                  f"characters, a name at most {MAX_NAME_CHARS}")
    with pytest.raises(ProgramError) as info:
        check_name("Loop", "point")
    assert info.value.message == "'Loop' cannot name a point: LOOP is a keyword of the language"


def test_names_in_a_program_text_longer_than_the_limit_are_errors():
    long = "p" * (MAX_NAME_CHARS + 1)
    text = (f"PROGRAM {long}\n  VAR {long}x = 1\n  MOVJ {long} VJ=10%\nEND\nPOINTS\n"
            f"  {long} = JOINT(0, 0, 0, 0, 30, 0)\n")
    _, errors = check_text(text, f"{long}.prg")
    assert [(e.line, e.column) for e in errors] == [(1, 1), (2, 7), (6, 3)]
    assert [e.message.split(": ")[1] for e in errors] == [
        f"it has {MAX_NAME_CHARS + 1} characters, a name at most {MAX_NAME_CHARS}",
        f"it has {MAX_NAME_CHARS + 2} characters, a name at most {MAX_NAME_CHARS}",
        f"it has {MAX_NAME_CHARS + 1} characters, a name at most {MAX_NAME_CHARS}"]
    assert "cannot name a program" in errors[0].message
    assert "cannot name a variable" in errors[1].message
    assert "cannot name a point" in errors[2].message


def test_a_call_of_a_name_no_file_can_have_is_an_error_not_an_oserror(tmp_path, robot):
    from controller.language import ProgramLibrary

    library = ProgramLibrary(tmp_path, robot)
    long = "x" * 300                # longer than a file name may be (OSError 36 before)
    _, errors = check_text(f"PROGRAM t\n  CALL {long}\nEND\n", "t.prg", robot, library)
    assert [(e.line, e.column) for e in errors] == [(2, 8)]
    assert errors[0].message.startswith(f"CALL {'x' * 40}: 'xxxx")
    assert errors[0].message.endswith(f"it has 300 characters, a name at most {MAX_NAME_CHARS}")
    assert library.path(long) is None and library.path("pick\n") is None


def test_the_library_lists_and_finds_only_programs_with_good_names(tmp_path):
    from controller.language import ProgramLibrary

    for name in ("pick", "evil\n", "two words", "x" * 100):
        (tmp_path / f"{name}.prg").write_text(f"PROGRAM {name}\nEND\n")
    library = ProgramLibrary(tmp_path)
    assert library.names() == ["pick"]
    assert library.path("evil\n") is None and library.path("pick") == tmp_path / "pick.prg"
