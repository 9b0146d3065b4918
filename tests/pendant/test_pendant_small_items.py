"""Small things of issue 26 (item 10): the teach dialog starts in the field the operator must
fill, the jog speed reads in mm/s and deg/s."""

from __future__ import annotations

from pendant.screens.dialogs import TeachDialog
from pendant.screens.jog import jog_speed_text
from pendant.snapshot import JointInfo, RobotInfo

from pendant_helpers import press, visible_text, wait_for
from test_pendant_pilot import SIZE, ready_to_move


async def test_with_no_program_open_the_teach_dialog_asks_for_the_program_first(app, programs_dir):
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await wait_for(pilot, lambda: bool(app.programs), "the program list")
        await press(pilot, "p")
        await wait_for(pilot, lambda: isinstance(app.screen, TeachDialog), "the teach dialog")
        await wait_for(pilot, lambda: app.focused is not None and app.focused.id == "teach-program", "the program field focused")
        await press(pilot, *"weld_seam", "enter", "enter")   # the name typed is the program's; P1 as suggested
        path = programs_dir / "weld_seam.prg"
        await wait_for(pilot, lambda: path.exists() and "P1" in path.read_text(), "P1 taught into weld_seam.prg")
        assert not (programs_dir / "taught.prg").exists()


async def test_the_jog_speed_reads_in_mm_per_s_and_deg_per_s(app):
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.robot is not None, "the robot described")
        settings = app.screen.query_one("#jog-settings")
        await wait_for(pilot, lambda: "deg/s" in visible_text(settings), "joint jog speeds in deg/s")
        await press(pilot, "j")                                    # world frame
        await wait_for(pilot, lambda: "25 % = 25 mm/s, 5 deg/s" in visible_text(settings), "the TCP's jog speed")


def test_joint_jog_speed_is_the_joints_share_of_its_maximum():
    robot = RobotInfo("r", tuple(JointInfo(f"J{i}", -180, 180, v) for i, v in enumerate((180, 180, 225, 360, 360, 600), 1)), ())
    assert jog_speed_text("joint", 50, robot, 3) == "50 % = J3 11.2 deg/s"
    assert jog_speed_text("joint", 100, robot) == "100 % = 18-60 deg/s"
    assert jog_speed_text("tool", 10, None) == "10 % = 10 mm/s, 2 deg/s"


def test_a_command_line_that_cannot_work_exits_2(capsys):
    from pendant.cli import main

    for address in ("nohost", "host:port", "127.0.0.1:99999"):
        assert main(["--connect", address]) == 2
        assert "--connect" in capsys.readouterr().err
