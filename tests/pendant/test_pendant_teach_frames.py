"""The position readout in the active tool and frame (the flange on request), and the
calibration screen with the active tool, a frame's orientation and a question before a result
with a warning is saved (issue 26, item 6, the pendant's side)."""

from __future__ import annotations

import numpy as np

from controller.motion.rotations import matrix_to_pose
from controller.robot import load_robot
from controller.teach.table import load_table
from pendant.screens.calibration import CalibrationScreen
from pendant.screens.dialogs import ChoiceDialog, NameDialog

from pendant_helpers import press, visible_text, wait_for
from test_pendant_teach_tools import SIZE, ready_to_move

TOOLS = "tools:\n  gripper: [0, 0, 100, 0, 0, 0]\nframes:\n  pallet: [300, -100, 150, 0, 0, 30]\n"


def shown_values(readout) -> list[float]:
    """X Y Z RX RY RZ as the readout prints them."""
    lines = visible_text(readout).splitlines()
    return [float(line.split()[1]) for line in lines if line.split() and line.split()[0] in ("X", "Y", "Z", "RX", "RY", "RZ")]


def expected(T: np.ndarray) -> np.ndarray:
    p = matrix_to_pose(T)
    return np.concatenate([p[:3] * 1000.0, np.degrees(p[3:])])


async def test_the_readout_is_the_active_tool_in_the_active_frame_and_v_shows_the_flange(app, programs_dir):
    (programs_dir / "tools.yaml").write_text(TOOLS)
    table = load_table(programs_dir / "tools.yaml")
    tool, frame = table.transform("TOOL", "gripper"), table.transform("FRAME", "pallet")
    robot = load_robot("sr4c")
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "f2", "u")
        screen = app.screen
        await wait_for(pilot, lambda: screen.named["tools"] == "gripper", "the gripper active")
        await press(pilot, "n")
        await wait_for(pilot, lambda: screen.named["frames"] == "pallet", "the pallet frame active")
        readout, title = screen.query_one("#cart-readout"), screen.query_one("#cart-title")
        q = np.radians(app.snapshot.joints)
        tip = expected(np.linalg.inv(frame) @ robot.fk(q, tool=tool))
        await wait_for(pilot, lambda: np.allclose(shown_values(readout), tip, atol=0.011), f"the gripper's tip in the pallet frame {tip}")
        assert "TCP gripper in pallet" in visible_text(title)
        await press(pilot, "v")
        flange = expected(np.linalg.inv(frame) @ robot.fk(q, tool=np.eye(4)))
        await wait_for(pilot, lambda: np.allclose(shown_values(readout), flange, atol=0.011), "the flange in the pallet frame")
        assert "flange in pallet" in visible_text(title)
        assert abs(shown_values(readout)[2] - tip[2]) > 50.0   # 100 mm of tool between them


async def test_calibration_shows_the_active_tool_a_frames_orientation_and_asks_before_a_warned_save(app, programs_dir):
    (programs_dir / "tools.yaml").write_text(TOOLS)
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "f2", "u")
        await wait_for(pilot, lambda: app.screen.named["tools"] == "gripper", "the gripper active")
        await press(pilot, "k")
        await wait_for(pilot, lambda: isinstance(app.screen, CalibrationScreen), "the calibration screen")
        screen: CalibrationScreen = app.screen
        panel = screen.query_one("#calibration-panel")
        assert "active tool: gripper" in visible_text(panel)
        await press(pilot, "m", "m")                                     # frame, 3 points
        assert "touched with tool: gripper" in visible_text(panel)
        # three touches a few mm apart (recorded as Enter would): the result carries a warning
        screen.wizard.touches = [[0, 0, 0, 0, 30, 0], [1, 0, 0, 0, 30, 0], [0, 0.5, 0.5, 0, 30, 0]]
        await press(pilot, "c")
        await wait_for(pilot, lambda: screen.wizard.result is not None, "the calculated frame")
        assert screen.wizard.result["warning"]
        await wait_for(pilot, lambda: "orientation RX" in visible_text(panel), "the frame's orientation on the panel")
        await press(pilot, "ctrl+s")
        await wait_for(pilot, lambda: isinstance(app.screen, ChoiceDialog), "the question before saving a warned result")
        await press(pilot, "c")                                          # cancel: nothing saved
        await wait_for(pilot, lambda: app.screen is screen, "back on the calibration screen")
        assert "table" not in (programs_dir / "tools.yaml").read_text()
        await press(pilot, "ctrl+s")
        await wait_for(pilot, lambda: isinstance(app.screen, ChoiceDialog), "the question again")
        await press(pilot, "s")                                          # save anyway
        await wait_for(pilot, lambda: isinstance(app.screen, NameDialog), "the name")
        await press(pilot, *"table", "enter")
        await wait_for(pilot, lambda: "table" in (programs_dir / "tools.yaml").read_text(), "the frame saved as asked")
