"""The teaching tools walked through on the pendant (pilot) against the in-process controller:
move to a point and touch it up (F3), step back and cycle times (F4), tool calibration (F2, K)."""

from __future__ import annotations

import asyncio
import math
import re

import numpy as np
import pytest

from controller.motion.rotations import pose_to_matrix, rpy_to_matrix
from controller.robot import load_robot
from controller.teach.table import load_table
from pendant.screens.calibration import CalibrationScreen
from pendant.screens.program import ProgramScreen
from pendant.widgets.cycle_times import CycleTimePanel

from pendant_helpers import press, visible_text, wait_for

SIZE = (130, 40)

TDEMO = """\
PROGRAM tdemo
  MOVJ HOME VJ=50% FINE
  MOVJ P1 VJ=50% FINE
  MOVL P2 V=200mm/s FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  P1 = JOINT(10, 10, 10, 0, 50, 0)
  P2 = JOINT(-10, 15, 5, 0, 50, 0)
"""
P1 = (10, 10, 10, 0, 50, 0)
HOME = (0, 0, 0, 0, 30, 0)


async def ready_to_move(app, pilot) -> None:
    await wait_for(pilot, lambda: app.snapshot.connected and app.snapshot.state != "booting", "the first state event")
    await wait_for(pilot, lambda: app.in_control and app.programs, "control and the program list")
    await press(pilot, "f10")
    await wait_for(pilot, lambda: app.snapshot.servo, "servo on after F10")
    await press(pilot, "f9")
    await wait_for(pilot, lambda: app.snapshot.enabling == "enabled", "the enabling switch reported enabled")


def at(app, joints, tol=0.05) -> bool:
    return app.snapshot.state in ("idle", "held") and np.allclose(app.snapshot.joints, joints, atol=tol) \
        and max(abs(v) for v in app.snapshot.joint_velocities) < 1e-3


async def test_move_to_a_point_then_touch_it_up_on_the_program_screen(app, programs_dir):
    (programs_dir / "tdemo.prg").write_text(TDEMO)
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "f3")
        program: ProgramScreen = app.screen
        program.open("tdemo")
        await wait_for(pilot, lambda: program.program_name == "tdemo" and not program.dirty, "tdemo open")
        program.editor.focus()
        program.editor.move_cursor((2, 4))                 # line 3: MOVJ P1
        await press(pilot, "ctrl+f")
        await wait_for(pilot, lambda: app.snapshot.state == "jogging", "the slow approach to start")
        await wait_for(pilot, lambda: at(app, P1), "the robot at P1", timeout=60)
        # jog J1 by +5 deg, then store that pose into P2 (cursor on line 4: MOVL P2)
        await press(pilot, "f2", "i", "right_square_bracket", "q")
        await wait_for(pilot, lambda: at(app, (15, 10, 10, 0, 50, 0)), "J1 jogged by 5 deg", timeout=30)
        await press(pilot, "f3")
        before = (programs_dir / "tdemo.prg").read_text()
        program.editor.move_cursor((3, 4))
        await press(pilot, "ctrl+t")
        await wait_for(pilot, lambda: (programs_dir / "tdemo.prg").read_text() != before, "the touch-up saved")
        after = (programs_dir / "tdemo.prg").read_text()
        changed = [(a, b) for a, b in zip(before.splitlines(), after.splitlines()) if a != b]
        assert len(changed) == 1 and changed[0][1].lstrip().startswith("P2 = ")
        assert re.search(r"JOINT\(15(\.0+)?, 10(\.0+)?, 10", changed[0][1])
        await wait_for(pilot, lambda: program.editor.text == after, "the editor reloaded with the new P2")
        assert program.editor.cursor_location[0] == 3
        # a line that is no motion is refused, and nothing is written
        program.editor.move_cursor((0, 0))
        await press(pilot, "ctrl+t")
        await pilot.pause(0.5)
        assert (programs_dir / "tdemo.prg").read_text() == after


async def test_step_back_and_forward_and_the_cycle_times_on_the_run_screen(app, programs_dir):
    (programs_dir / "tdemo.prg").write_text(TDEMO)
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "f3")
        app.screen.open("tdemo")
        await wait_for(pilot, lambda: app.screen.program_name == "tdemo", "tdemo open")
        await press(pilot, "f4")
        run = app.screen
        held = lambda: app.snapshot.program_state == "held" and app.snapshot.state == "held" \
            and max(abs(v) for v in app.snapshot.joint_velocities) < 1e-3   # noqa: E731
        for line in (2, 3, 4):
            await press(pilot, "s")
            await wait_for(pilot, lambda: held() and app.snapshot.line in (line, line + 1) and
                           app.snapshot.state == "held", f"the step over line {line}", timeout=60)
        p2 = app.snapshot.joints
        await press(pilot, "b")                           # back over MOVL P2: at P1
        await wait_for(pilot, lambda: held() and at(app, P1), "stepped back to P1", timeout=60)
        await press(pilot, "b")                           # back over MOVJ P1: at HOME
        await wait_for(pilot, lambda: held() and at(app, HOME), "stepped back to HOME", timeout=60)
        await press(pilot, "s")                           # forward again: P1
        await wait_for(pilot, lambda: held() and at(app, P1), "stepped forward to P1", timeout=60)
        await press(pilot, "c")
        await wait_for(pilot, lambda: app.snapshot.program_state == "done", "the program to its end", timeout=60)
        np.testing.assert_allclose(app.snapshot.joints, p2, atol=0.05)
        panel = run.query_one(CycleTimePanel)
        await wait_for(pilot, lambda: panel.display and "last" in visible_text(panel), "the cycle-time panel")
        assert "best" not in visible_text(panel).split("\n")[0], "a held cycle is never the best"
        await press(pilot, "r")
        await wait_for(pilot, lambda: app.snapshot.program_state == "running", "the run to start", timeout=30)
        await wait_for(pilot, lambda: app.snapshot.program_state == "done", "the full run to its end", timeout=60)
        await wait_for(pilot, lambda: "best" in visible_text(panel), "the best cycle shown")
        text = visible_text(panel)
        assert "MOVJ P1" in text and "MOVL P2" in text
        best = app.snapshot.cycle_time["best"]
        assert f"best {best:.3f} s" in text


def _touch_joints(tool, spike, tilts):
    robot = load_robot("sr4c")
    down = rpy_to_matrix(np.array([np.pi, 0.0, 0.0]))
    q, out = robot.home, []
    for tilt in tilts:
        T = np.eye(4)
        T[:3, :3] = rpy_to_matrix(np.radians(tilt)) @ down
        T[:3, 3] = spike
        q = robot.ik_nearest(T, q, tool=tool)
        out.append(np.degrees(q))
    return out


async def test_calibrate_a_tool_with_four_touches_on_the_calibration_screen(app, programs_dir):
    tool = pose_to_matrix(np.array([0.012, -0.025, 0.180, 0.0, 0.0, 0.0]))
    touches = _touch_joints(tool, np.array([0.45, 0.05, 0.35]), [(0, 0, 0), (35, 0, 0), (0, 35, 90), (-30, -30, 180)])
    points = "\n".join(f"  T{i + 1} = JOINT(" + ", ".join(f"{v:.6f}" for v in q) + ")" for i, q in enumerate(touches))
    moves = "\n".join(f"  MOVJ T{i + 1} VJ=50% FINE" for i in range(4))
    (programs_dir / "touches.prg").write_text(f"PROGRAM touches\n{moves}\nEND\n\nPOINTS\n{points}\n")
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "f2", "k")
        await wait_for(pilot, lambda: isinstance(app.screen, CalibrationScreen), "the calibration screen")
        screen: CalibrationScreen = app.screen
        panel = screen.query_one("#calibration-panel")
        await wait_for(pilot, lambda: "TCP, 4 points" in visible_text(panel) and "touch 1" in visible_text(panel), "the wizard's first step")
        for i, q in enumerate(touches):
            # the operator jogs the tip onto the spike; here the robot is brought there by a
            # slow approach to the pose, then the pose is recorded with Enter as after a jog
            reply = await asyncio.to_thread(app.connection.command, "move_to_point", program="touches", line=i + 2)
            assert reply.ok, reply.error
            await wait_for(pilot, lambda: app.snapshot.state == "idle" and np.allclose(app.snapshot.joints, q, atol=1e-3), f"touch {i + 1} reached", timeout=60)
            await press(pilot, "enter")
            await wait_for(pilot, lambda: len(screen.wizard.touches) == i + 1, f"touch {i + 1} recorded")
        await press(pilot, "c")
        await wait_for(pilot, lambda: screen.wizard.result is not None, "the calculated tool")
        result = screen.wizard.result
        np.testing.assert_allclose(result["tool"][:3], [12.0, -25.0, 180.0], atol=0.01)
        assert result["warning"] is None and result["max_error_mm"] < 0.01
        assert "x=12.000 y=-25.000 z=180.000" in visible_text(panel)
        await press(pilot, "ctrl+s")
        await pilot.pause(0.2)
        await press(pilot, *"spike_tool", "enter")
        tools = programs_dir / "tools.yaml"
        await wait_for(pilot, lambda: tools.exists() and "spike_tool" in tools.read_text(), "the tool saved")
        table = load_table(programs_dir / "tools.yaml")
        np.testing.assert_allclose(table.transform("TOOL", "spike_tool")[:3, 3], tool[:3, 3], atol=1e-5)
        # the frame method next: its first touch is the origin, touched with the tool just saved
        await press(pilot, "m", "m")
        assert screen.wizard.key == "frame" and screen.wizard.touches == []
        assert "origin" in visible_text(panel) and "spike_tool" in visible_text(panel)
        await press(pilot, "ctrl+w")
        await wait_for(pilot, lambda: not isinstance(app.screen, CalibrationScreen), "back on the jog screen")


async def test_jog_about_a_named_tools_tcp_on_the_jog_screen(app, programs_dir):
    (programs_dir / "tools.yaml").write_text("tools:\n  gripper: [50, 0, 120, 0, 0, 0]\n")
    tool = load_table(programs_dir / "tools.yaml").transform("TOOL", "gripper")
    robot = load_robot("sr4c")
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "f2", "i", "right_square_bracket")          # incremental, 5 deg/mm
        await press(pilot, "t")                                         # J5 +5: off the wrist singularity
        await wait_for(pilot, lambda: at(app, (0, 0, 0, 0, 35, 0)), "J5 jogged", timeout=30)
        await press(pilot, "u")
        screen = app.screen
        await wait_for(pilot, lambda: screen.named["tools"] == "gripper" and "gripper" in visible_text(screen.query_one("#jog-named")), "the gripper active")
        before = robot.fk(np.radians(app.snapshot.joints), tool=tool)
        await press(pilot, "j", "j")                                    # tool frame
        await press(pilot, "h")                                         # RZ minus
        await wait_for(pilot, lambda: app.snapshot.state == "jogging", "the jog to start", timeout=10)
        await wait_for(pilot, lambda: app.snapshot.state == "idle" and max(abs(v) for v in app.snapshot.joint_velocities) < 1e-3, "the step done", timeout=30)
        after = robot.fk(np.radians(app.snapshot.joints), tool=tool)
        assert np.linalg.norm(after[:3, 3] - before[:3, 3]) < 2e-5, "the gripper's tip stayed put"
        turn = before[:3, :3].T @ after[:3, :3]
        assert math.degrees(math.atan2(turn[1, 0], turn[0, 0])) == pytest.approx(-5.0, abs=0.01)
