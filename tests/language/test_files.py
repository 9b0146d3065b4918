"""Program files: byte-identical round trip, teaching one line, atomic saves, UTF-8."""

import os
from pathlib import Path

import numpy as np
import pytest

from controller.errors import ProgramError
from controller.language import parse, save, set_point_line, teach_point
from controller.language.files import read_text, taught_line, write_atomic
from controller.language.points import cart_to_matrix

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"

SHIPPED = sorted(PROGRAMS.glob("*.prg"))

ODD = ("; odd   spacing, tabs and CRLF are kept\r\n"
       "program Odd\t; lower-case keywords\r\n"
       "   movj   p1 vj=20%\r\n"
       "\r\n"
       "end\r\n"
       "points\r\n"
       "\tp1 = joint(0, 0, 0, 0, 30, 0)   ; home-ish\r\n"
       "  p3 = JOINT(10, 0, 0, 0, 30, 0)")


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_parse_then_save_is_byte_identical(path, tmp_path):
    text = read_text(path)
    out = tmp_path / path.name
    save(parse(text, str(path)), out)
    assert out.read_bytes() == path.read_bytes()


def test_round_trip_keeps_crlf_tabs_and_case(tmp_path):
    out = tmp_path / "odd.prg"
    save(parse(ODD, "odd.prg"), out)
    assert out.read_bytes() == ODD.encode("utf-8")


def changed_lines(before: str, after: str) -> list[tuple[str, str]]:
    a, b = before.splitlines(keepends=True), after.splitlines(keepends=True)
    assert len(b) in (len(a), len(a) + 1)
    if len(b) == len(a):
        return [(x, y) for x, y in zip(a, b) if x != y]
    for i, (x, y) in enumerate(zip(a, b)):
        if x != y:
            assert a[i:] == b[i + 1:], "an insertion must leave the rest alone"
            return [("", b[i])]
    return [("", b[-1])]


def test_teaching_replaces_exactly_one_line_and_keeps_its_comment(robot, tmp_path):
    path = tmp_path / "odd.prg"
    path.write_bytes(ODD.encode())
    q = np.radians([5, -10, 20, 0, 45, 30])
    entry = teach_point(path, "P1", q, robot)
    after = path.read_bytes().decode()
    [(old, new)] = changed_lines(ODD, after)
    assert old == "\tp1 = joint(0, 0, 0, 0, 30, 0)   ; home-ish\r\n"
    assert new == f"\t{entry}  ; home-ish\r\n"
    assert entry.startswith("P1 = CART(") and "JOINT(5, -10, 20, 0, 45, 30)" in entry


def test_teaching_a_new_point_adds_one_line_after_the_table(robot, tmp_path):
    path = tmp_path / "odd.prg"
    path.write_bytes(ODD.encode())
    entry = teach_point(path, "P2", np.radians([0, 0, 0, 0, 30, 0]), robot)
    # The last line only gets the line break it lacked; the entry follows with the file's CRLF.
    assert path.read_bytes().decode() == ODD + "\r\n" + f"  {entry}\r\n"
    assert entry.startswith("P2 = CART(385, 0, 654.378, -150, 0, -90) CONF=FUF JOINT(0, 0, 0,")
    assert "P2" in parse(path.read_text(), "odd.prg").points


def test_teaching_into_a_program_without_a_table_adds_one(robot):
    text = "PROGRAM t\n  WAIT 1s\nEND\n"
    new = set_point_line(text, "P1", "P1 = JOINT(0, 0, 0, 0, 30, 0)")
    assert new == text + "\nPOINTS\n  P1 = JOINT(0, 0, 0, 0, 30, 0)\n"


def test_taught_values_are_exact_joints_and_matching_cartesian(robot):
    q = np.radians([-166.61, 29.83, 129.9, 0, 20.27, -103.39])
    line = taught_line("P1", q, robot)
    program = parse(f"PROGRAM t\n  WAIT 1s\nEND\nPOINTS\n  {line}\n", "t.prg")
    p1 = program.points["P1"]
    assert np.allclose(np.radians(p1.joint), q, atol=1e-7)
    T = robot.fk(q)
    assert np.allclose(cart_to_matrix(p1.cart)[:3, 3], T[:3, 3], atol=1e-6)
    assert p1.conf == "BUF"


def test_teaching_in_a_user_frame_stores_frame_coordinates(robot):
    frame = cart_to_matrix([300, -100, 150, 0, 0, 0])
    q = np.radians([0, 0, 0, 0, 30, 0])
    line = taught_line("P", q, robot, world2frame=frame)
    cart = parse(f"PROGRAM t\n  WAIT 1s\nEND\nPOINTS\n  {line}\n", "t.prg").points["P"].cart
    world = robot.fk(q)[:3, 3] * 1e3
    assert np.allclose(cart[:3], world - [300, -100, 150], atol=1e-3)


def test_teaching_a_bad_name_is_refused_and_the_file_unchanged(robot, tmp_path):
    path = tmp_path / "odd.prg"
    path.write_bytes(ODD.encode())
    with pytest.raises(ProgramError, match="'MOVL' cannot name a point"):
        teach_point(path, "MOVL", np.zeros(6), robot)
    assert path.read_bytes() == ODD.encode()


def test_atomic_write_leaves_no_temporary_file_and_replaces_whole(tmp_path):
    path = tmp_path / "a.prg"
    path.write_text("old")
    write_atomic(path, "new text ü")
    assert path.read_text(encoding="utf-8") == "new text ü"
    assert sorted(os.listdir(tmp_path)) == ["a.prg"]


def test_a_failed_write_keeps_the_old_file(tmp_path):
    path = tmp_path / "a.prg"
    path.write_text("old")

    with pytest.raises(TypeError):
        write_atomic(path, 42)   # not text: nothing may be half-written
    assert path.read_text() == "old"
    assert sorted(os.listdir(tmp_path)) == ["a.prg"]


def test_non_utf8_file_is_an_error_at_its_position(tmp_path):
    path = tmp_path / "latin.prg"
    path.write_bytes(b"PROGRAM latin\n  ; K\xf6ln\nEND\n")
    with pytest.raises(ProgramError) as info:
        read_text(path)
    assert (info.value.line, info.value.column) == (2, 6)
    assert "not UTF-8" in info.value.message


def test_library_sees_edits_of_a_called_program(folder, robot):
    folder.write("inner", "PROGRAM inner\n  WAIT 1s\nEND\n")
    folder.write("outer", "PROGRAM outer\n  CALL inner\nEND\n")
    assert folder.lib.errors_of("outer") == []
    folder.write("inner", "PROGRAM inner\n  WAIT 1\nEND\n")
    [err] = folder.lib.errors_of("outer")
    assert err.message == (f"CALL inner: inner.prg has 1 error (first: {folder.path}/inner.prg:2:8: "
                           "WAIT needs a unit: write WAIT 1s)")
    (folder.path / "inner.prg").unlink()
    [err] = folder.lib.errors_of("outer")
    assert err.message == f"CALL inner: no program inner.prg in {folder.path}"


def test_teaching_over_a_tool_entry_is_refused(robot, tmp_path):
    path = tmp_path / "t.prg"
    text = "PROGRAM t\n  WAIT 1s\nEND\nPOINTS\n  G = TOOL(0, 0, 100, 0, 0, 0)\n"
    path.write_text(text)
    with pytest.raises(ProgramError, match="G is a tool in the POINTS table"):
        teach_point(path, "G", np.radians([0, 0, 0, 0, 30, 0]), robot)
    assert path.read_text() == text


def test_a_byte_order_mark_is_kept_and_ignored(tmp_path):
    text = "\ufeffPROGRAM bom\n  WAIT 1s\nEND\n"
    program = parse(text, "bom.prg")
    assert program.name == "BOM" and program.line == 1 and program.column == 1
    save(program, tmp_path / "bom.prg")
    assert (tmp_path / "bom.prg").read_bytes() == text.encode("utf-8")


def test_a_point_taught_in_a_frame_with_a_tool_checks_clean_where_it_is_used(robot, folder):
    from controller.language import check_text

    source = (PROGRAMS / "palletise.prg").read_text(encoding="utf-8")
    path = folder.write("palletise", source)
    program = parse(source, str(path))
    tool = cart_to_matrix(program.points["GRIPPER"].cart)
    frame = cart_to_matrix(program.points["PALLET"].cart)
    # The robot stands a little beside ABOVE; the operator teaches ABOVE there.
    target = frame @ cart_to_matrix([100, 60, 170, 180, 0, 10])
    q = robot.ik_nearest(target, robot.home, tool=tool)
    teach_point(path, "ABOVE", q, robot, world2frame=frame, tool=tool)
    after = path.read_text(encoding="utf-8")
    [(old, new)] = changed_lines(source, after)
    assert old.startswith("  ABOVE = CART(90, 70, 150,")
    assert new.startswith("  ABOVE = CART(100, 60, 170,")
    _, errors = check_text(after, str(path), robot, folder.lib)
    assert [str(e) for e in errors] == []
