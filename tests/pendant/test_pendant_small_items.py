"""Small things of issue 26 (item 10): the teach dialog starts in the field the operator must
fill, the jog speed reads in mm/s and deg/s."""

from __future__ import annotations

from pendant.screens.dialogs import TeachDialog
from pendant.screens.jog import jog_speed_text
from pendant.snapshot import JogSpeeds, JointInfo, RobotInfo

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


def test_the_jog_speed_is_the_controllers_speed_at_100_percent_times_the_share():
    joints = tuple(JointInfo(f"J{i}", -180, 180, 100) for i in range(1, 7))
    robot = RobotInfo("r", joints, (), jog=JogSpeeds((18, 18, 22.5, 36, 36, 60), 250.0, 45.0))
    assert jog_speed_text("joint", 50, robot, 3) == "50 % = J3 11.2 deg/s"
    assert jog_speed_text("joint", 100, robot) == "100 % = 18-60 deg/s"
    assert jog_speed_text("tool", 10, robot) == "10 % = 25 mm/s, 4.5 deg/s"
    assert jog_speed_text("tool", 10, None) == "10 %"            # not told yet: no figure made up
    assert jog_speed_text("world", 10, RobotInfo("r", joints, ())) == "10 %"


def test_the_jog_speeds_come_from_the_controllers_robot_description(app):
    """``get_robot`` names the jog speeds at 100 % (the pendant imports nothing of the kernel):
    what the pendant shows is the controller's word; a bad figure is not shown."""
    reply = app.connection.command("get_robot")
    assert reply.ok, reply.error
    jog = RobotInfo.from_reply(reply.data).jog
    assert jog is not None and jog.linear == reply.data["jog"]["linear_mm_s"] > 0
    assert jog.joints == tuple(reply.data["jog"]["joint_deg_s"]) and len(jog.joints) == 6
    assert JogSpeeds.from_reply({"joint_deg_s": [1e999] * 6, "linear_mm_s": 100, "angular_deg_s": 20}) is None
    assert JogSpeeds.from_reply({"joint_deg_s": [1] * 6, "linear_mm_s": "x", "angular_deg_s": 20}) is None


def test_a_command_line_that_cannot_work_exits_2(capsys):
    from pendant.cli import main

    for address in ("nohost", "host:port", "127.0.0.1:99999"):
        assert main(["--connect", address]) == 2
        assert "--connect" in capsys.readouterr().err
