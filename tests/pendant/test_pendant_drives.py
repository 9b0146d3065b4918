"""The drives screen and a collision, through the pilot, on drives that feel the arm (the dynamics
plant: gravity, holding brakes, collision supervision) of the in-process controller."""

from __future__ import annotations

import asyncio
import re

import pytest

from pendant.app import PendantApp
from pendant.connection import Connection
from pendant.embedded import ManualLockstep, TakingTurns
from pendant.screens.alarms import AlarmsScreen
from pendant.screens.dialogs import PercentDialog, parse_percentages
from pendant.screens.drives import DrivesScreen
from pendant.widgets.frame_monitor import FrameMonitor
from pendant_helpers import make_controller, press, visible_text, wait_for

SIZE = (130, 40)

LOADED = """\
PROGRAM loaded
  LOAD(2.5, 0, 10, 40)
  MOVJ HOME VJ=20% FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 35, 0)
"""


@pytest.fixture
def drive_options() -> dict:
    return {"plant": "dynamics"}


def notifications(app) -> list:
    """The notifications the app shows (textual keeps them on the app)."""
    return list(getattr(app, "_notifications", []))


def brakes(app) -> list[str]:
    """The brake column of the drive table as it reads."""
    table = app.screen.query_one("#drive-table")
    return [table.get_cell(str(axis), "brake").plain for axis in range(1, 7)]


def payload_line(app) -> str:
    return visible_text(app.screen.query_one("#payload"))


async def servo_and_enabling(app, pilot) -> None:
    await wait_for(pilot, lambda: app.in_control and app.snapshot.state == "servo_off", "control, servo off")
    await press(pilot, "f10")
    await wait_for(pilot, lambda: app.snapshot.servo, "servo on after F10")
    await press(pilot, "f9")
    await wait_for(pilot, lambda: app.snapshot.enabling == "enabled", "the enabling switch reported enabled")


async def test_the_brakes_read_closed_with_the_servo_off_and_open_after_servo_on(app):
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.in_control and app.snapshot.state == "servo_off", "control, servo off")
        await press(pilot, "f7")
        await wait_for(pilot, lambda: isinstance(app.screen, DrivesScreen), "the drives screen")
        await wait_for(pilot, lambda: brakes(app) == ["closed"] * 6, "every brake closed with the servo off")
        assert "none" in payload_line(app)
        await press(pilot, "f10")
        await wait_for(pilot, lambda: brakes(app) == ["open"] * 6, "every brake open after servo on")
        # the drives hold the arm: J2 (the shoulder) carries gravity, the column is % of rated
        # (the figures are drawn at their own pace: compared when those of the state shown are)
        await wait_for(pilot, lambda: app.screen.figures_time == app.snapshot.time, "the figures of the state shown")
        table = app.screen.query_one("#drive-table")
        j2 = float(table.get_cell("2", "torque %"))
        assert abs(j2) > 1.0 and j2 == pytest.approx(app.snapshot.drives[1].torque, abs=0.051)
        await press(pilot, "f10")
        await wait_for(pilot, lambda: brakes(app) == ["closed"] * 6, "the brakes closed again after servo off")


async def test_a_brake_change_shows_with_its_state_and_frames_stream_only_while_the_screen_is_shown(app, paced):
    """The figures of the drives screen are drawn at a reader's pace, its words are not: the
    state that first reports the brakes open shows them open on the screen. The CAN monitor
    costs the bus stream only while it is shown: leaving the screen stops the stream."""
    controller, _ = paced
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.in_control and app.snapshot.state == "servo_off", "control, servo off")
        await press(pilot, "f7")
        await wait_for(pilot, lambda: any(s.monitor_frames for s in controller.hub.sessions), "frames streaming to the drives screen")
        await wait_for(pilot, lambda: brakes(app) == ["closed"] * 6, "every brake closed with the servo off")
        await press(pilot, "f10")
        seen: list[tuple[list[str], list[str]]] = []
        while not all(d.brake == "open" for d in app.snapshot.drives):
            seen.append(([d.brake for d in app.snapshot.drives], brakes(app)))
            await pilot.pause(0.01)
        assert brakes(app) == ["open"] * 6   # in the same frame as the state, not at the figures' next turn
        words = {"closed": "closed", "releasing": "releasing", "open": "open", "fault": "FAULT"}
        assert all(shown == [words[b] for b in state] for state, shown in seen)
        monitor = app.screen.query_one("#frame-monitor")
        await wait_for(pilot, lambda: monitor.received > 0, "frames in the monitor")
        await press(pilot, "f2")
        await wait_for(pilot, lambda: not any(s.monitor_frames for s in controller.hub.sessions), "the stream off once the screen is left")


@pytest.mark.parametrize("drive_options", [{"plant": "inertia"}], ids=["inertia plant"])
async def test_the_payload_line_shows_set_load_and_a_programs_load(app, programs_dir):
    """What the controller assumes, whatever the plant carries (on the dynamics plant a LOAD
    that differs from the real payload is a collision alarm: the model torques are wrong)."""
    (programs_dir / "loaded.prg").write_text(LOADED, encoding="utf-8")
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.in_control and app.snapshot.state == "servo_off", "control, servo off")
        await press(pilot, "f7")
        app.send("set_load", mass=4.0, cz=60.0)
        await wait_for(pilot, lambda: "4 kg" in payload_line(app), "the payload of set_load")
        assert "CoG (0, 0, 60) mm" in payload_line(app)
        await servo_and_enabling(app, pilot)
        app.send("load_program", program="loaded")
        await wait_for(pilot, lambda: app.snapshot.program == "loaded", "the program loaded")
        app.send("run")
        await wait_for(pilot, lambda: app.snapshot.program_state == "done", "the run done", timeout=60)
        await wait_for(pilot, lambda: "2.5 kg" in payload_line(app), "the payload of the program's LOAD")
        assert "CoG (0, 10, 40) mm" in payload_line(app)


async def test_a_collision_mid_program_is_announced_with_its_axis_and_the_way_out(app):
    async with app.run_test(size=SIZE) as pilot:
        await servo_and_enabling(app, pilot)
        app.send("load_program", program="lemniscate")
        await wait_for(pilot, lambda: app.snapshot.program == "lemniscate", "lemniscate loaded")
        await press(pilot, "f4", "r")
        await wait_for(pilot, lambda: app.snapshot.state == "running" and app.snapshot.tcp_speed > 20.0,
                       "the run to move", timeout=30)
        before = len(notifications(app))
        app.action_inject_fault(1, "collision")
        await wait_for(pilot, lambda: any(a.code == "0xFF0B" for a in app.snapshot.alarms), "the collision alarm")
        alarm = next(a for a in app.snapshot.alarms if a.code == "0xFF0B")
        assert alarm.axis is not None
        name = app.robot.joints[alarm.axis - 1].name
        await wait_for(pilot, lambda: any(n.title.startswith("COLLISION") for n in notifications(app)[before:]),
                       "the collision notice")
        notice = next(n for n in notifications(app)[before:] if n.title.startswith("COLLISION"))
        assert notice.title == f"COLLISION on axis {alarm.axis} ({name})"
        assert notice.severity == "error"
        assert re.search(r"Torque residual [+-][\d.]+ N m", notice.message)   # the controller's residual
        assert "the program is interrupted" in notice.message
        assert "Ctrl+R resets" in notice.message and "T1 (F2" in notice.message and "F4, C continues" in notice.message
        assert app.snapshot.state == "fault"
        # the alarm screen: the headline with its axis, and the way out under the list
        await press(pilot, "f6")
        await wait_for(pilot, lambda: isinstance(app.screen, AlarmsScreen), "the alarms screen")
        table = app.screen.query_one("#alarm-table")
        await wait_for(pilot, lambda: table.row_count >= 1, "the alarm listed")
        row = table.get_row(str(alarm.id))
        assert row[3] == str(alarm.axis)
        assert row[5].plain.startswith(f"COLLISION on axis {alarm.axis} ({name}): ")
        advice = app.screen.query_one("#alarm-advice")
        assert advice.display and "Ctrl+R resets" in visible_text(advice)
        await press(pilot, "ctrl+r")
        await wait_for(pilot, lambda: app.snapshot.state != "fault" and not app.snapshot.active_alarms,
                       "the fault reset and the alarm acknowledged")
        await wait_for(pilot, lambda: not app.screen.query_one("#alarm-advice").display, "the advice gone with the alarm")


async def test_the_collision_sensitivity_set_on_the_drives_screen_is_the_controllers_and_the_map_follows(app):
    """C on the drives screen: one percentage for every axis (a wrong entry is refused in the
    dialog, nothing sent); the controller then reports it in force, and the map's line shows the
    smallest force detected at the TCP in the pose now, the controller's own figure."""
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.in_control and app.snapshot.connected, "control")
        await press(pilot, "f7")
        await wait_for(pilot, lambda: isinstance(app.screen, DrivesScreen), "the drives screen")
        drives = app.screen
        line = lambda: visible_text(drives.query_one("#collision-map"))  # noqa: E731
        await wait_for(pilot, lambda: drives.collision_map is not None and "100 %" in line(), "the map at 100 %")
        fresh = app.connection.command("collision_map")
        assert fresh.ok, fresh.error
        assert f"{fresh.data['weakest_n']:.0f} N in any direction" in line(), line()
        await press(pilot, "c")
        await wait_for(pilot, lambda: isinstance(app.screen, PercentDialog), "the sensitivity dialog")
        await press(pilot, "end", *["backspace"] * 6, *"80,x", "enter")
        await wait_for(pilot, lambda: "2 values" in visible_text(app.screen.query_one("#name-error")),
                       "the wrong entry named")   # "80,x": two values, neither one nor six
        assert app.connection.command("collision_sensitivity").data["in_force"] == [100.0] * 6   # nothing sent
        await press(pilot, "end", *["backspace"] * 6, *"80", "enter")
        await wait_for(pilot, lambda: app.connection.command("collision_sensitivity").data["in_force"] == [80.0] * 6,
                       "the controller's sensitivity 80 %")
        await wait_for(pilot, lambda: "80 %" in line(), "the line at 80 %")
        fresh = app.connection.command("collision_map")
        assert fresh.data["in_force"] == [80.0] * 6
        await wait_for(pilot, lambda: f"{fresh.data['weakest_n']:.0f} N in any direction" in line(), "the map at 80 %")


def test_a_sensitivity_entry_is_one_percentage_or_six_and_a_wrong_one_is_named():
    assert parse_percentages(" 80 ") == 80.0 and parse_percentages("80%") == 80.0
    assert parse_percentages("100, 100 80,100 100 100") == [100.0, 100.0, 80.0, 100.0, 100.0, 100.0]
    for text, words in (("", "0 values"), ("1 2", "2 values"), ("100,x,1,1,1,1", "value 2 'x' is not a number"),
                        ("nan", "value 1 'nan' is out of range"), ("1e999", "out of range"), ("-5", "out of range")):
        with pytest.raises(ValueError, match=re.escape(words)):
            parse_percentages(text)



@pytest.fixture
def by_hand(programs_dir):
    """The app on a lockstep controller (the inertia plant) advanced by the test."""
    vc = make_controller(programs_dir, "lockstep", None)
    clock = ManualLockstep(vc)
    pendant = PendantApp(Connection(TakingTurns(vc.connect(), clock), description="test controller"))
    yield pendant, vc, clock
    pendant.connection.close()
    vc.shutdown()


async def test_the_monitor_filter_runs_in_the_controller_and_the_frames_left_out_are_counted(by_hand):
    """A filter typed on the drives screen goes to the controller, which sends only the frames it
    passes, a screenful per state event at most: the monitor shows the newest of them and the
    count of the passing frames it never got (a trace's overrun counter)."""
    app, controller, clock = by_hand
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.in_control, "control")
        await press(pilot, "f7")
        await wait_for(pilot, lambda: any(s.monitor_frames for s in controller.hub.sessions), "frames monitored")
        await press(pilot, "slash", *"180:7F0", "enter")   # the six drives' TPDO1: 1500 frames/s
        watch = next(s.frame_watch for s in controller.hub.sessions if s.frame_watch)
        monitor = app.screen.query_one(FrameMonitor)
        assert watch.text == "180:7F0" and watch.rows == monitor.size.height   # a screenful, not the bus's thousands
        await asyncio.to_thread(clock.advance, 0.2)   # four state events, a batch before each
        got = lambda: app.connection.frame_counts.get("passed", -1) - app.connection.frame_counts.get("left_out", 0)
        await wait_for(pilot, lambda: controller.time - app.snapshot.time < 0.05 and got() == monitor.received,
                       "every batch in the monitor")
        counts = app.connection.frame_counts
        assert counts["filter"] == "180:7F0" and monitor.received <= 4 * monitor.size.height < counts["passed"]
        shown = monitor.shown()
        assert len(shown) == monitor.size.height and {f["id"] for f in shown} <= set(range(0x181, 0x187))
        assert shown[-1]["t"] > app.snapshot.time - controller.period   # the newest: of the cycle before the last state
        await wait_for(pilot, lambda: visible_text(app.screen.query_one("#monitor-counts")).strip()
                       == f"{counts['left_out']:,} left out", "the left-out count shown")
