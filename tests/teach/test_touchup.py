"""Touch-up: the point of the motion under the cursor takes the robot's pose; nothing else
changes."""

import numpy as np
import pytest

from controller.errors import ProgramError
from controller.language import ProgramLibrary, check_text
from controller.language.parser import parse_program
from controller.language.points import cart_to_matrix
from controller.robot import load_robot
from controller.teach.touchup import touch_up, touch_up_target

TEXT = """\
; a program with comments, CRLF-free, odd spacing
PROGRAM t
  MOVJ HOME VJ=50% FINE          ; start
  TOOL gripper
  FRAME desk
  IF DI[1] THEN
    MOVL   A  V=100mm/s
  ENDIF
  MOVC A B V=100mm/s
  MOVL OFFS(B, 0, 0, 10) V=100mm/s
  WAIT 1s
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  A = CART(100, 50, 200, 180, 0, 0)    ; taught by hand
  B = CART(150, 0, 200, 180, 0, 0)
  desk = FRAME(300, 0, 200, 0, 0, 0)
"""
Q = np.radians([5, 10, 5, 0, 60, 10])


@pytest.fixture(scope="module")
def robot():
    return load_robot("sr4c")


@pytest.fixture
def library(tmp_path, robot):
    (tmp_path / "tools.yaml").write_text("tools:\n  gripper: [0, 0, 100, 0, 0, 0]\n")
    return ProgramLibrary(tmp_path, robot)


def changed_lines(a, b):
    la, lb = a.splitlines(keepends=True), b.splitlines(keepends=True)
    assert len(la) == len(lb)
    return [i + 1 for i, (x, y) in enumerate(zip(la, lb)) if x != y]


def test_touch_up_changes_exactly_the_point_under_the_cursor(robot, library):
    new, entry = touch_up(TEXT, "t.prg", 7, None, Q, robot, library)
    assert changed_lines(TEXT, new) == [16]
    assert new.splitlines()[15] == f"  {entry}  ; taught by hand"
    # the CART is the gripper's TCP in the frame desk, the JOINT the robot's
    program, errors = check_text(new, "t.prg", robot, library)
    pdef = program.points["A"]
    np.testing.assert_allclose(np.radians(pdef.joint), Q, atol=1e-7)
    world2tcp = cart_to_matrix([300, 0, 200, 0, 0, 0]) @ cart_to_matrix(pdef.cart)
    tool = cart_to_matrix([0, 0, 100, 0, 0, 0])
    np.testing.assert_allclose(world2tcp[:3, 3], robot.fk(Q, tool=tool)[:3, 3], atol=1e-5)
    assert errors == []          # JOINT and CART agree for the gripper in desk where A is used


def test_on_a_circle_the_column_picks_the_point(robot, library):
    line = TEXT.splitlines()[8]
    new, _ = touch_up(TEXT, "t.prg", 9, line.index("B") + 1, Q, robot, library)
    assert changed_lines(TEXT, new) == [17]
    new, _ = touch_up(TEXT, "t.prg", 9, line.index("A") + 1, Q, robot, library)
    assert changed_lines(TEXT, new) == [16]
    with pytest.raises(ProgramError, match="MOVC moves to 2 points: put the cursor on the one"):
        touch_up(TEXT, "t.prg", 9, None, Q, robot, library)


def test_the_tool_and_frame_in_effect_are_followed_in_text_order():
    program, _ = parse_program(TEXT, "t.prg")
    assert touch_up_target(program, 3).tool == "TOOL0"
    target = touch_up_target(program, 7)
    assert (target.point, target.tool, target.frame) == ("A", "GRIPPER", "DESK")


@pytest.mark.parametrize("line, match", [
    (11, "line 11 is no motion instruction"),
    (4, "line 4 is no motion instruction"),
    (10, r"the target is OFFS\(B, ...\): touch up B"),
    (99, "line 99 is no motion instruction"),
])
def test_a_line_without_a_plain_point_is_refused_and_nothing_changes(line, match, robot,
                                                                      library, tmp_path):
    with pytest.raises(ProgramError, match=match) as info:
        touch_up(TEXT, "t.prg", line, None, Q, robot, library)
    assert info.value.line == line


def test_a_joint_point_stays_a_taught_point_with_both_values(robot, library):
    new, entry = touch_up(TEXT, "t.prg", 3, None, Q, robot, library)
    assert changed_lines(TEXT, new) == [15]
    assert entry.startswith("HOME = CART(") and "JOINT(5, 10, 5, 0, 60, 10)" in entry
    assert new.splitlines()[2] == "  MOVJ HOME VJ=50% FINE          ; start"


def test_bad_joints_are_refused(robot, library):
    with pytest.raises(ValueError, match=r"\(6,\).*\(5,\)"):
        touch_up(TEXT, "t.prg", 7, None, np.zeros(5), robot, library)
