"""The teaching tools through the API: touch-up, move to a point, record a touch, calibrate a
tool and a frame, cycle times in the snapshot."""

import math

import numpy as np
import pytest

from controller.language.files import read_text
from controller.motion.rotations import pose_to_matrix, rpy_to_matrix
from controller.runtime.kernel.states import State
from controller.teach.table import load_table
from runtime_helpers import MOVES

TOOL = pose_to_matrix(np.array([0.012, -0.025, 0.180, 0.0, 0.0, 0.0]))   # a gripper's tip
SPIKE = np.array([0.45, 0.05, 0.35])                                     # the fixed reference point
TILTS = [(0, 0, 0), (35, 0, 0), (0, 35, 90), (-30, -30, 180)]


def _joints_text(q):
    return "JOINT(" + ", ".join(f"{math.degrees(v):.6f}" for v in q) + ")"


def _touch_program(robot, tilts, name="touches"):
    """A program whose motions go to flange poses touching SPIKE with TOOL from ``tilts``."""
    down = rpy_to_matrix(np.array([np.pi, 0.0, 0.0]))
    q_near, points, moves = robot.home, [], []
    for i, tilt in enumerate(tilts):
        world2tcp = np.eye(4)
        world2tcp[:3, :3] = rpy_to_matrix(np.radians(tilt)) @ down
        world2tcp[:3, 3] = SPIKE
        q_near = robot.ik_nearest(world2tcp, q_near, tool=TOOL)
        points.append(f"  T{i + 1} = {_joints_text(q_near)}")
        moves.append(f"  MOVJ T{i + 1} VJ=50% FINE")
    return f"PROGRAM {name}\n" + "\n".join(moves) + "\nEND\n\nPOINTS\n" + "\n".join(points) + "\n"


def _move_to(cabinet, op, program, line):
    reply = op.ok("move_to_point", program=program, line=line)
    op.wait_state(State.JOGGING, 1.0)
    op.wait_state(State.IDLE, 60.0)
    return reply


def test_move_to_point_and_record_touches_calibrate_a_tool_within_0_01_mm(cabinet, op, programs):
    (programs / "touches.prg").write_text(_touch_program(cabinet.robot, TILTS))
    op.ready("T2")
    touches = []
    for line in (2, 3, 4, 5):
        _move_to(cabinet, op, "touches", line)
        touches.append(op.ok("record_touch")["joints"])
    result = op.ok("calibrate_tool", touches=touches, save_as="gripper")
    np.testing.assert_allclose(result["tool"][:3], TOOL[:3, 3] * 1e3, atol=0.01)
    assert result["max_error_mm"] < 0.01 and result["warning"] is None
    assert len(result["errors_mm"]) == 4 and "mean error" in result["summary"]
    table = load_table(programs / "tools.yaml")
    np.testing.assert_allclose(table.transform("TOOL", "gripper")[:3, 3], TOOL[:3, 3], atol=1e-5)


def test_nearly_parallel_touches_warn_and_nothing_is_saved_without_a_name(cabinet, op, programs):
    robot = cabinet.robot
    text = _touch_program(robot, [(0, 0, 0), (3, 0, 0), (0, 3, 0), (-3, -3, 0)], "alike")
    touches = [[float(v) for v in line.split("(")[1].rstrip(")").split(",")]
               for line in text.splitlines() if "= JOINT(" in line]
    result = op.ok("calibrate_tool", touches=touches)
    assert result["warning"] and "saved" in result and result["saved"] is None
    assert not (programs / "tools.yaml").exists()


def test_calibrate_frame_from_three_touches_recovers_a_known_frame(cabinet, op, programs):
    robot = cabinet.robot
    world2frame = pose_to_matrix(np.array([0.42, -0.08, 0.30, 0.0, 0.0, math.radians(25)]))
    down = rpy_to_matrix(np.array([np.pi, 0.0, 0.0]))
    q, joints = robot.home, []
    for local in ([0, 0, 0], [0.15, 0, 0], [0.05, 0.12, 0]):
        T = np.eye(4)
        T[:3, :3] = down
        T[:3, 3] = (world2frame @ np.array([*local, 1.0]))[:3]
        q = robot.ik_nearest(T, q)
        joints.append(list(np.degrees(q)))
    result = op.ok("calibrate_frame", origin=joints[0], on_x=joints[1], in_xy=joints[2], save_as="table")
    np.testing.assert_allclose(result["frame"][:3], world2frame[:3, 3] * 1e3, atol=1e-3)
    np.testing.assert_allclose(result["frame"][5], 25.0, atol=1e-3)
    table = load_table(programs / "tools.yaml")
    np.testing.assert_allclose(table.transform("FRAME", "table"), world2frame, atol=1e-5)
    bad = op.cmd("calibrate_frame", origin=joints[0], on_x=joints[0], in_xy=joints[2])
    assert not bad.ok and "from the origin" in bad.error
    bad = op.cmd("calibrate_frame", origin=[1, 2, 3], on_x=joints[1], in_xy=joints[2])
    assert not bad.ok and "six joint values" in bad.error
    bad = op.cmd("calibrate_frame", origin=joints[0], on_x=joints[1], in_xy=joints[2], tool="nosuch")
    assert not bad.ok and "no tool 'nosuch'" in bad.error


def test_move_to_point_needs_t1_or_t2_and_the_enabling_switch(cabinet, op, programs):
    op.ready("AUTO", enabling=False)
    reply = op.cmd("move_to_point", program="moves", line=3)
    assert not reply.ok and "AUTO" in reply.error
    op.ok("set_mode", mode="T1")
    reply = op.cmd("move_to_point", program="moves", line=3)
    assert not reply.ok and "enabling" in reply.error
    op.enable()
    reply = op.cmd("move_to_point", program="moves", line=5)
    assert not reply.ok and "no motion" in reply.error
    op.ok("move_to_point", program="moves", line=3)
    op.advance(0.5)
    q_mid = cabinet.kernel.supervisor.q_cmd.copy()
    op.release()                                  # letting go of the switch stops the approach
    op.wait_state(State.IDLE, 5.0)
    assert np.linalg.norm(cabinet.kernel.supervisor.q_cmd - q_mid) < math.radians(5)
    assert cabinet.kernel.machine.state == State.IDLE


def test_touch_up_changes_exactly_the_point_under_the_cursor(cabinet, op, programs):
    op.ready("T2")
    before = read_text(programs / "moves.prg")
    op.ok("jog", frame="joint", axis=1, direction=1, mode="incremental", step=5.0)
    op.wait_state(State.IDLE, 10.0)
    q_taught = cabinet.kernel.supervisor.q_cmd.copy()
    reply = op.ok("touch_up", program="moves", line=4)      # MOVL B
    assert reply["point"] == "B"
    after = read_text(programs / "moves.prg")
    old, new = before.splitlines(keepends=True), after.splitlines(keepends=True)
    changed = [i for i, (a, b) in enumerate(zip(old, new)) if a != b]
    assert len(old) == len(new) and len(changed) == 1
    assert new[changed[0]].lstrip().startswith("B = ")
    # the program checks clean, and moving to the point of line 4 goes to the new B
    _move_to(cabinet, op, "moves", 2)
    assert np.max(np.abs(cabinet.kernel.supervisor.q_cmd - q_taught)) > math.radians(1)
    _move_to(cabinet, op, "moves", 4)
    np.testing.assert_allclose(cabinet.kernel.supervisor.q_cmd, q_taught, atol=1e-6)
    reply = op.cmd("touch_up", program="moves", line=6)     # WAIT: no motion
    assert not reply.ok and "no motion" in reply.error
    assert read_text(programs / "moves.prg") == after


def test_the_snapshot_has_last_best_and_per_line_cycle_times(cabinet, op, programs):
    op.ready("T2")
    op.ok("load_program", program="moves")
    assert cabinet.snapshot()["cycle_time"]["last"] is None
    op.ok("run")
    op.advance(0.3)
    running = cabinet.snapshot()["cycle_time"]
    assert running["running"] > 0.2 and running["last"] is None
    op.wait_state(State.IDLE, 60.0)
    ct = cabinet.snapshot()["cycle_time"]
    assert ct["last"] > 1.0 and ct["best"] == ct["last"] and ct["last_complete"] is True
    lines = [row["line"] for row in ct["per_line"]]
    assert lines == sorted(lines) and {3, 4, 6} <= set(lines)
    assert sum(row["seconds"] for row in ct["per_line"]) == pytest.approx(ct["last"], abs=0.05)
    wait = next(row for row in ct["per_line"] if row["line"] == 6)
    assert wait["seconds"] == pytest.approx(0.2, abs=0.01)
    # a held cycle is the last one, never the best
    op.ok("run")
    op.advance(0.5)
    op.ok("hold")
    op.advance(0.5)
    op.ok("continue")
    op.wait_state(State.IDLE, 60.0)
    ct2 = cabinet.snapshot()["cycle_time"]
    assert ct2["last"] > ct["last"] and ct2["best"] == ct["best"]
    # an edit forgets the figures
    op.ok("save_program", program="moves", text=MOVES)
    assert cabinet.snapshot()["cycle_time"]["best"] is None


def test_touches_spun_about_the_tool_axis_are_refused_and_a_good_result_reports_its_uncertainty(cabinet, op, programs):
    robot = cabinet.robot

    def joints(tilts):
        text = _touch_program(robot, tilts, "spun")
        return [[float(v) for v in line.split("(")[1].rstrip(")").split(",")]
                for line in text.splitlines() if "= JOINT(" in line]

    reply = op.cmd("calibrate_tool", touches=joints([(0, 0, 0), (0, 0, 90), (0, 0, 180), (0, 0, 270)]),
                   save_as="spun")
    assert not reply.ok and "undetermined" in reply.error
    assert not (programs / "tools.yaml").exists()
    result = op.ok("calibrate_tool", touches=joints(TILTS))
    assert 0.0 <= result["tcp_uncertainty_mm"] < 0.01 and len(result["tcp_sigma_mm"]) == 3
    assert "TCP uncertainty" in result["summary"]
