"""Move to a point and touch-up honour the program's own TOOL and FRAME: the tool tip, not the
flange, goes to a CART point taught in a user frame, and a touch-up right after the move rewrites
nothing (as on every vendor's pendant: the target is the TCP in the active frame)."""

import math

import numpy as np

from controller.language.files import read_text
from controller.motion.rotations import pose_to_matrix
from controller.runtime.kernel.states import State

TOOL_MM = (0.0, 0.0, 100.0, 0.0, 0.0, 0.0)
FRAME_MM = (300.0, -100.0, 150.0, 0.0, 0.0, 30.0)
TARGET_MM = (90.0, 70.0, 150.0, 180.0, 0.0, 0.0)

PROGRAM = f"""PROGRAM tooltip
  TOOL GRIP
  FRAME UF
  MOVJ HOME_J VJ=50% FINE
  MOVJ ABOVE VJ=40% FINE
END

POINTS
  GRIP = TOOL({", ".join(map(str, TOOL_MM))})
  UF = FRAME({", ".join(map(str, FRAME_MM))})
  HOME_J = JOINT(0, 0, 0, 0, 90, 0)
  ABOVE = CART({", ".join(map(str, TARGET_MM))})
"""


def _matrix(values_mm_deg):
    v = np.asarray(values_mm_deg, dtype=float)
    return pose_to_matrix(np.concatenate([v[:3] * 1e-3, np.radians(v[3:])]))


def _joints(op):
    """The robot's joints as the teach tools record them [rad]."""
    return np.radians(np.asarray(op.ok("record_touch")["joints"], dtype=float))


def _joints_now(op):
    """The joints in the state the pendant shows, also while moving [rad]."""
    return np.radians(np.asarray(op.ok("get_state")["joints"], dtype=float))


def test_move_to_a_cart_point_under_a_tool_in_a_user_frame_puts_the_tool_tip_there(cabinet, op, programs):
    (programs / "tooltip.prg").write_text(PROGRAM)
    op.ready("T2")
    op.ok("move_to_point", program="tooltip", line=5)
    op.wait_state(State.JOGGING, 1.0)
    op.wait_state(State.IDLE, 60.0)
    q = _joints(op)
    world2tcp = cabinet.robot.fk(q, tool=_matrix(TOOL_MM))
    world2target = _matrix(FRAME_MM) @ _matrix(TARGET_MM)
    assert np.linalg.norm(world2tcp[:3, 3] - world2target[:3, 3]) < 1e-5      # 0.01 mm
    angle = math.acos(np.clip((np.trace(world2tcp[:3, :3].T @ world2target[:3, :3]) - 1) / 2, -1, 1))
    assert angle < math.radians(0.01)
    before = read_text(programs / "tooltip.prg")
    op.ok("touch_up", program="tooltip", line=5)
    assert read_text(programs / "tooltip.prg") == before


def test_run_from_a_line_approaches_with_the_tool_tip_not_the_flange(cabinet, op, programs):
    (programs / "tooltip.prg").write_text(PROGRAM)
    op.ready("AUTO", enabling=False)
    op.ok("load_program", program="tooltip")
    op.ok("run", from_line=5)                      # MOVJ ABOVE: the approach goes there first
    tool, world2frame = _matrix(TOOL_MM), _matrix(FRAME_MM)
    frame2world = np.linalg.inv(world2frame)
    heights = []
    for _ in range(400):
        heights.append((frame2world @ cabinet.robot.fk(_joints_now(op), tool=tool))[2, 3])
        if op.state() == State.IDLE:
            break
        op.advance(0.05)
    assert op.state() == State.IDLE
    # the tool tip comes down to the point above the pallet, never 100 mm into it
    assert min(heights) > TARGET_MM[2] * 1e-3 - 1e-5
    assert abs(heights[-1] - TARGET_MM[2] * 1e-3) < 1e-5


SHIPPED = __import__("pathlib").Path(__file__).resolve().parents[2] / "programs"

BRANCH = """PROGRAM branch
  TOOL GRIP
  IF DI[5]=ON THEN
    MOVJ SPARE VJ=40% FINE
  ENDIF
END

POINTS
  GRIP = TOOL(0, 0, 100, 0, 0, 0)
  SPARE = CART(350, 150, 300, 180, 0, 0)
"""


def _move_and_wait(op, program, line):
    reply = op.ok("move_to_point", program=program, line=line)
    op.wait_state(State.JOGGING, 1.0)
    op.wait_state(State.IDLE, 60.0)
    return reply


def test_move_to_a_motion_inside_loops_uses_the_values_a_run_has_there(cabinet, op, programs):
    (programs / "palletise.prg").write_text((SHIPPED / "palletise.prg").read_text())
    op.ready("T2")
    reply = _move_and_wait(op, "palletise", 19)     # MOVL OFFS(PLACE0, row*pitch_x, col*pitch_y, 0) in two FORs
    assert reply["values"] == "run" and "line 19" in reply["message"]
    pallet, place0 = _matrix((300, -100, 150, 0, 0, 0)), _matrix((0, 0, 0, 180, 0, 0))
    world2tcp = cabinet.robot.fk(_joints(op), tool=_matrix(TOOL_MM))
    # row 0, column 0: the first place, the gripper's tip on it
    assert np.linalg.norm(world2tcp[:3, 3] - (pallet @ place0)[:3, 3]) < 1e-5


def test_move_to_a_motion_in_a_branch_not_taken_goes_to_the_point_as_taught_and_says_so(cabinet, op, programs):
    (programs / "branch.prg").write_text(BRANCH)
    op.ready("T2")
    reply = _move_and_wait(op, "branch", 4)
    assert reply["values"] == "taught" and "never reaches line 4" in reply["message"]
    world2tcp = cabinet.robot.fk(_joints(op), tool=_matrix(TOOL_MM))
    assert np.linalg.norm(world2tcp[:3, 3] - np.array([0.35, 0.15, 0.30])) < 1e-5
