"""The pendant driven through its own pilot against the real in-process controller (realtime)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from pendant.screens.program import ProgramScreen
from pendant.screens.run import RunScreen
from pendant.widgets.program_editor import ProgramTextArea
from pendant.widgets.readouts import JointReadout
from dataclasses import replace

from pendant.widgets.status_bar import StatusBar, status_text

from pendant_helpers import palette, press, visible_text, wait_for

SIZE = (130, 40)


async def ready_to_move(app, pilot) -> None:
    """Servo on (F10) and hold the enabling switch (F9), as an operator does in T1."""
    await wait_for(pilot, lambda: app.snapshot.connected and app.snapshot.state != "booting", "the first state event")
    await wait_for(pilot, lambda: app.in_control, "control of the controller")
    await press(pilot, "f10")
    await wait_for(pilot, lambda: app.snapshot.servo, "servo on after F10")
    await press(pilot, "f9")
    await wait_for(pilot, lambda: app.snapshot.enabling == "enabled", "the enabling switch reported enabled")


async def run_and_hold(app, pilot) -> None:
    """Ready to move, run the lemniscate (F4, R), hold it (H) once it moves; it stands on its path."""
    await ready_to_move(app, pilot)
    app.send("load_program", program="lemniscate")
    await wait_for(pilot, lambda: app.snapshot.program == "lemniscate", "lemniscate loaded")
    await press(pilot, "f4", "r")
    await wait_for(pilot, lambda: app.snapshot.state == "running" and app.snapshot.tcp_speed > 1.0, "the run to move")
    await press(pilot, "h")
    await wait_for(pilot, lambda: app.snapshot.state == "held" and app.snapshot.tcp_speed < 0.01, "held, standing on the path")


async def jog_increment(app, pilot, key: str, axis: int) -> None:
    before = app.snapshot.joints[axis - 1]
    await press(pilot, key)
    await wait_for(pilot, lambda: abs(app.snapshot.joints[axis - 1] - before) > 4.9 and app.snapshot.state == "idle",
                   f"axis {axis} to move one 5 deg increment and stop")


async def test_jog_an_axis_and_see_its_readout_change(app):
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        readout = app.screen.query_one(JointReadout)
        start = app.snapshot.joints[1]
        assert f"{start:9.2f}".strip() in visible_text(readout)
        await press(pilot, "i", "right_square_bracket")  # incremental, step 1 -> 5 deg
        await jog_increment(app, pilot, "w", 2)  # J2 plus
        moved = app.snapshot.joints[1]
        assert moved == pytest.approx(start + 5.0, abs=0.05)
        await wait_for(pilot, lambda: f"{app.snapshot.joints[1]:9.2f}".strip() in visible_text(readout), "the J2 readout to show the new value")
        # continuous: one key press moves, and the motion stops by itself once the key no longer repeats
        await press(pilot, "i")
        await press(pilot, "s")
        await wait_for(pilot, lambda: app.snapshot.joints[1] < moved - 0.1, "a continuous jog to move J2 down")
        await wait_for(pilot, lambda: app.snapshot.state == "idle" and not any(app.snapshot.joint_velocities), "the continuous jog to stop after the last repeat")
        stopped = app.snapshot.joints[1]
        await pilot.pause(0.5)
        assert app.snapshot.joints[1] == stopped  # and it stays stopped


async def test_teach_three_points_write_save_run(app, programs_dir):
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "i", "right_square_bracket", *["plus"] * 3)  # incremental 5 deg steps at 100 %
        await press(pilot, "f3", "ctrl+n")
        await press(pilot, *"demo", "enter")
        program: ProgramScreen = app.screen
        await wait_for(pilot, lambda: (programs_dir / "demo.prg").exists() and program.program_name == "demo", "demo.prg created")
        taught = []
        for insert, (key, axis) in zip(("ctrl+g", "ctrl+l", "ctrl+l"), (("e", 3), ("w", 2), ("e", 3))):
            await press(pilot, "f2")
            await jog_increment(app, pilot, key, axis)
            taught.append(np.array(app.snapshot.joints))
            await press(pilot, "f3")
            lines_before = program.editor.document.line_count
            await press(pilot, insert)
            await wait_for(pilot, lambda: program.editor.document.line_count == lines_before + 2, f"{insert} to teach a point and insert its motion")
        await press(pilot, "ctrl+s")
        await wait_for(pilot, lambda: not program.dirty, "the program saved")
        saved = (programs_dir / "demo.prg").read_text()
        body = [line.split()[0:2] for line in saved.splitlines() if re.match(r"\s+MOV", line)]
        assert body == [["MOVJ", "P1"], ["MOVL", "P2"], ["MOVL", "P3"]]
        assert all(re.search(rf"^\s*P{i}\s*=", saved, re.M) for i in (1, 2, 3))
        assert not program.editor.errors

        await press(pilot, "f4")
        run: RunScreen = app.screen
        await press(pilot, *["minus"] * 7)  # override 30 %: slow enough to watch each line
        await wait_for(pilot, lambda: app.snapshot.override == 30, "override 30 %")
        await press(pilot, "r")
        seen: list[int] = []

        def watch() -> bool:
            marked = run.listing._current_line
            if marked and (not seen or seen[-1] != marked):
                seen.append(marked)
            return app.snapshot.program_state not in ("running", "ready") and bool(seen)

        await wait_for(pilot, watch, "the program to run to its end", timeout=60)
        lines = saved.splitlines()
        motion_lines = [i + 1 for i, line in enumerate(lines) if re.match(r"\s+MOV", line)]
        assert [line for line in seen if line in motion_lines] == motion_lines
        assert app.snapshot.state == "idle", app.snapshot
        np.testing.assert_allclose(app.snapshot.joints, taught[-1], atol=0.05)


async def test_estop_during_a_run(app):
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "f4", "o")
        await pilot.pause(0.1)
        picker = app.screen
        names = picker.choices
        await press(pilot, *["down"] * names.index("lemniscate"), "enter")
        await wait_for(pilot, lambda: app.snapshot.program == "lemniscate", "lemniscate loaded")
        await press(pilot, "r")
        await wait_for(pilot, lambda: app.snapshot.state == "running" and app.snapshot.tcp_speed > 1.0, "the run to move")
        await press(pilot, "f12")
        await wait_for(pilot, lambda: app.snapshot.estop and app.snapshot.state == "estop", "the E-stop state")
        await wait_for(pilot, lambda: max(abs(v) for v in app.snapshot.joint_velocities) < 0.01, "the arm to stand")
        bar = app.screen.query_one(StatusBar)
        assert "E-STOP" in visible_text(bar.query_one("#status-text"))
        assert app.snapshot.enabling != "enabled"
        await press(pilot, "ctrl+r")
        await wait_for(pilot, lambda: not app.snapshot.estop and app.snapshot.state not in ("estop", "fault"), "release and reset")
        await pilot.click("#estop-button")  # the red button does the same as F12
        await wait_for(pilot, lambda: app.snapshot.estop, "the E-stop pressed by the red button")


async def test_syntax_error_shown_at_its_line(app):
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: "pick_place" in app.programs, "the program list")
        await press(pilot, "f3")
        program: ProgramScreen = app.screen
        program.open("pick_place")
        await wait_for(pilot, lambda: program.program_name == "pick_place" and not program.dirty, "pick_place open")
        await wait_for(pilot, lambda: program.editor.errors == [] and "no errors" in visible_text(program.query_one("#program-errors")), "a clean check")
        editor: ProgramTextArea = program.editor
        row = next(i for i, line in enumerate(editor.document.lines) if line.strip().startswith("MOV"))
        editor.focus()
        editor.move_cursor((row, len(editor.document.get_line(row))))
        await press(pilot, *" BOGUS=1")
        await wait_for(pilot, lambda: any(e.line == row + 1 for e in editor.errors), f"an error at line {row + 1}")
        shown = visible_text(program.query_one("#program-errors"))
        assert f"{row + 1}:" in shown and "^" in shown
        assert any(h[2] == "error.line" for h in editor._highlights[row])
        await press(pilot, *["backspace"] * 8)
        await wait_for(pilot, lambda: editor.errors == [], "the error to go away once fixed")


async def test_drive_fault_raises_an_alarm_that_can_be_reset(app):
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "f7")
        await wait_for(pilot, lambda: app.focused is not None and app.focused.id == "drive-table", "the drive table focused")
        await press(pilot, "down", "down")  # axis 3 in the drive table
        await wait_for(pilot, lambda: app.focused.cursor_row == 2, "axis 3 selected")
        await press(pilot, "ctrl+f")
        await pilot.pause(0.1)
        await press(pilot, "down", "enter")  # encoder, the second kind (the drive sends EMCY 0x7305)
        await wait_for(pilot, lambda: any(a.active and a.axis == 3 for a in app.snapshot.alarms), "an active alarm on axis 3")
        assert app.snapshot.state == "fault"
        assert "ALM 0" not in visible_text(app.screen.query_one("#status-text"))
        await press(pilot, "f6")
        table = app.screen.query_one("#alarm-table")
        await wait_for(pilot, lambda: table.row_count >= 1, "the alarm listed")
        await press(pilot, "ctrl+r")
        await wait_for(pilot, lambda: app.snapshot.state != "fault" and not app.snapshot.active_alarms, "the fault reset and alarms acknowledged")


async def test_jog_in_the_world_frame_moves_the_tcp_along_x(app):
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await press(pilot, "j", "i", "right_square_bracket")  # world frame, incremental 5 mm
        assert "[world]" in visible_text(app.screen.query_one("#jog-settings"))
        x0, y0, z0 = app.snapshot.pose[:3]
        await press(pilot, "q")  # X plus
        await wait_for(pilot, lambda: app.snapshot.pose[0] > x0 + 4.9 and app.snapshot.state == "idle", "the TCP 5 mm further along X")
        x, y, z = app.snapshot.pose[:3]
        assert x == pytest.approx(x0 + 5.0, abs=0.05) and y == pytest.approx(y0, abs=0.05) and z == pytest.approx(z0, abs=0.05)


async def test_palette_servo_on_and_an_input_toggled(app):
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.in_control and app.snapshot.state == "servo_off", "control, servo off")
        await palette(pilot, "Servo on")
        await wait_for(pilot, lambda: app.snapshot.servo, "servo on from the command palette")
        await press(pilot, "f5")
        await wait_for(pilot, lambda: app.focused is not None and app.focused.id == "di-1", "DI[1] focused")
        await press(pilot, "enter")
        await wait_for(pilot, lambda: app.snapshot.inputs[0], "DI[1] on")
        assert "DI[1] ON" in str(app.screen.query_one("#di-1").label)


async def test_hold_continue_stop_a_run(app):
    async with app.run_test(size=SIZE) as pilot:
        await run_and_hold(app, pilot)
        held_line = app.snapshot.line
        await press(pilot, "c")
        await wait_for(pilot, lambda: app.snapshot.state == "running" and app.snapshot.tcp_speed > 1.0, "running again after continue")
        assert app.snapshot.line >= held_line
        await press(pilot, "x")
        await wait_for(pilot, lambda: app.snapshot.state == "idle" and app.snapshot.program_state == "stopped", "stopped")


async def test_jog_away_from_a_hold_and_continue_back_to_the_path(app):
    async with app.run_test(size=SIZE) as pilot:
        await run_and_hold(app, pilot)
        held = app.snapshot.joints
        await press(pilot, "f2", "i", "right_square_bracket")    # jog screen, incremental 5 deg
        await press(pilot, "q")                                   # J1 plus
        await wait_for(pilot, lambda: app.snapshot.state == "held" and abs(app.snapshot.joints[0] - held[0]) > 4.9,
                       "J1 jogged 5 deg away from the held program, held again")
        assert app.snapshot.program_state == "interrupted"
        assert "jogged off the path" in visible_text(app.screen.query_one("#status-text"))
        await press(pilot, "f4", "c")
        closest = [float("inf")]     # the robot passes where it was held (seen at 20 Hz), then the path

        def done() -> bool:
            closest[0] = min(closest[0], max(abs(a - b) for a, b in zip(app.snapshot.joints, held)))
            return app.snapshot.program_state == "done"
        await wait_for(pilot, done, "the run, back on its path, to its end", timeout=40)
        assert closest[0] < 1.5      # it went back (the jog had taken J1 5 deg away; samples come at 20 Hz or less)


async def test_teach_key_stores_the_pose_as_a_point(app, programs_dir):
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        await wait_for(pilot, lambda: bool(app.programs), "the program list")
        await press(pilot, "p")
        await wait_for(pilot, lambda: app.screen.__class__.__name__ == "TeachDialog", "the teach dialog")
        await press(pilot, "enter", "enter")  # program 'taught' (none open: its field first), point P1 as suggested
        path = programs_dir / "taught.prg"
        await wait_for(pilot, lambda: path.exists() and "P1" in path.read_text(), "P1 taught into taught.prg")
        assert re.search(r"^\s*P1\s*=.*JOINT\(", path.read_text(), re.M)


async def test_run_from_the_cursor_line(app):
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        app.send("load_program", program="lemniscate")
        await wait_for(pilot, lambda: app.snapshot.program == "lemniscate", "lemniscate loaded")
        await press(pilot, "f4")
        run: RunScreen = app.screen
        await wait_for(pilot, lambda: "SET DO[1]" in run.listing.text, "the listing")
        target = next(i for i, line in enumerate(run.listing.document.lines) if "SET DO[1]" in line)
        run.listing.focus()
        await press(pilot, *["down"] * target)
        assert run.listing.cursor_location[0] == target
        await press(pilot, "l")  # run from the cursor line: only SET DO[1]=ON is left
        await wait_for(pilot, lambda: app.snapshot.outputs[0] and app.snapshot.program_state == "done", "DO[1] set and the run done")
        assert app.snapshot.joints == pytest.approx((0, 0, 0, 0, 30, 0), abs=0.01)  # no motion was run


async def test_another_pendant_taking_control_leaves_this_one_watching(app, paced):
    from pendant.embedded import TakingTurns

    controller, pacer = paced
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.in_control and app.snapshot.control == app.session_id, "control")
        other = TakingTurns(controller.connect(), pacer)
        assert other.command("take_control", force=True).ok
        await wait_for(pilot, lambda: not app.in_control, "this pendant to notice it lost control")
        assert "VIEW ONLY" in visible_text(app.screen.query_one("#status-text"))
        await palette(pilot, "Take control")
        await wait_for(pilot, lambda: app.in_control and app.snapshot.control == app.session_id, "control taken back")
        other.close()


async def test_a_watchdog_drop_shows_the_controllers_reason_and_a_toast(app, paced):
    """The status bar shows the controller's enabling state and why, not the pendant's wish."""
    controller, pacer = paced
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        with pacer.lock:          # the controller's watchdog fires as if the refreshes had stopped
            controller.kernel.poll_enabling(controller.kernel.time + 1.0)
            controller.kernel.emit("state", controller.kernel.raw_state())
        await wait_for(pilot, lambda: any("watchdog released the enabling switch" in n.message
                                          for n in app._notifications), "a toast naming the watchdog")
    bar_text = status_text(replace(app.snapshot, enabling="released", enabling_reason="watchdog"), "JOG", True)
    assert "EN RELEASED (WATCHDOG)" in bar_text.plain
    held = status_text(replace(app.snapshot, state="held", hold_reason="enabling switch released by its watchdog"),
                       "RUN", True)
    assert "HELD" in held.plain and "watchdog" in held.plain
