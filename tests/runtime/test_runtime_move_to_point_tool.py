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
        heights.append((frame2world @ cabinet.robot.fk(_joints(op), tool=tool))[2, 3])
        if op.state() == State.IDLE:
            break
        op.advance(0.05)
    assert op.state() == State.IDLE
    # the tool tip comes down to the point above the pallet, never 100 mm into it
    assert min(heights) > TARGET_MM[2] * 1e-3 - 1e-5
    assert abs(heights[-1] - TARGET_MM[2] * 1e-3) < 1e-5
