"""Jogging in the active named tool and user frame (tools.yaml)."""

import math

import numpy as np
import pytest

from controller.runtime.kernel.states import State
from controller.teach.table import load_table

TABLE = "tools:\n  gripper: [50, 0, 120, 0, 0, 0]\nframes:\n  table: [450, -100, 200, 0, 0, 30]\n"


def _tables(programs):
    (programs / "tools.yaml").write_text(TABLE)
    table = load_table(programs / "tools.yaml")
    return table.transform("TOOL", "gripper"), table.transform("FRAME", "table")


def _ready(cabinet, op):
    op.ready("T2")
    op.ok("jog", frame="joint", axis=5, direction=1, mode="incremental", step=10.0)   # off the wrist singularity
    op.wait_state(State.IDLE, 10.0)


def test_a_tool_jog_turns_about_the_named_tools_tcp(cabinet, op, programs):
    tool, _ = _tables(programs)
    _ready(cabinet, op)
    before = cabinet.robot.fk(cabinet.kernel.supervisor.q_cmd, tool=tool)
    op.ok("jog", frame="tool", axis="rz", direction=1, mode="incremental", step=10.0, tool="gripper")
    op.wait_state(State.IDLE, 20.0)
    after = cabinet.robot.fk(cabinet.kernel.supervisor.q_cmd, tool=tool)
    assert np.linalg.norm(after[:3, 3] - before[:3, 3]) < 1e-5, "the gripper's tip stays put"
    turn = before[:3, :3].T @ after[:3, :3]
    assert math.degrees(math.atan2(turn[1, 0], turn[0, 0])) == pytest.approx(10.0, abs=1e-3)
    # continuous: held for half a second, the tip stays put too
    start = cabinet.robot.fk(cabinet.kernel.supervisor.q_cmd, tool=tool)[:3, 3]
    for _ in range(10):
        op.ok("jog", frame="tool", axis="rx", direction=1, tool="gripper")
        op.advance(0.05)
    op.ok("jog_stop")
    op.wait_state(State.IDLE, 5.0)
    moved = cabinet.robot.fk(cabinet.kernel.supervisor.q_cmd, tool=tool)[:3, 3]
    assert np.linalg.norm(moved - start) < 1e-4


def test_a_world_jog_in_a_user_frame_moves_along_its_axes(cabinet, op, programs):
    tool, frame = _tables(programs)
    _ready(cabinet, op)
    before = cabinet.robot.fk(cabinet.kernel.supervisor.q_cmd, tool=tool)[:3, 3]
    op.ok("jog", frame="world", axis="x", direction=1, mode="incremental", step=10.0,
          tool="gripper", user_frame="table")
    op.wait_state(State.IDLE, 20.0)
    moved = cabinet.robot.fk(cabinet.kernel.supervisor.q_cmd, tool=tool)[:3, 3] - before
    np.testing.assert_allclose(moved, 0.010 * frame[:3, 0], atol=1e-6)   # along the table's x (30 deg)


def test_unknown_names_are_refused_and_nothing_moves(cabinet, op, programs):
    _tables(programs)
    _ready(cabinet, op)
    q = cabinet.kernel.supervisor.q_cmd.copy()
    reply = op.cmd("jog", frame="tool", axis="x", direction=1, tool="nosuch")
    assert not reply.ok and "no tool 'nosuch'" in reply.error and "gripper" in reply.error
    reply = op.cmd("jog", frame="world", axis="x", direction=1, user_frame="nosuch")
    assert not reply.ok and "no frame 'nosuch'" in reply.error
    op.advance(0.2)
    assert np.array_equal(cabinet.kernel.supervisor.q_cmd, q)


def test_list_tools_names_the_cells_tools_and_frames(cabinet, op, programs):
    _tables(programs)
    data = op.ok("list_tools")
    assert data["tools"] == [{"name": "gripper", "values": [50.0, 0.0, 120.0, 0.0, 0.0, 0.0]}]
    assert [f["name"] for f in data["frames"]] == ["table"] and data["errors"] == []
    (programs / "tools.yaml").write_text("tools:\n  bad name: [1, 2]\n")
    data = op.ok("list_tools")
    assert data["errors"] and data["tools"] == []
