"""``pendant --robot kr6_r700``: jog, teach and run on the KUKA arm (pilot, in-process controller)."""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "pendant"))  # the pendant tests' helpers
from pendant_helpers import press, unique_channel, wait_for  # noqa: E402

SIZE = (130, 40)
ROBOT = "kr6_r700"


@pytest.fixture
def kuka_app(tmp_path, monkeypatch):
    from pendant.app import PendantApp
    from pendant.connection import Connection
    from pendant.embedded import PacedLockstep, TakingTurns
    from pendant.processes import virtual_controller_class

    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    programs = tmp_path / "programs"
    programs.mkdir()
    shutil.copy(Path(__file__).resolve().parents[2] / "programs" / "demos" / "demo_kuka.prg", programs)
    vc = virtual_controller_class()(robot=ROBOT, programs_dir=programs, clock="lockstep",
                                    channel=unique_channel())
    pacer = PacedLockstep(vc)
    app = PendantApp(Connection(TakingTurns(vc.connect(), pacer), description="test controller"))
    yield app, programs
    app.connection.close()
    pacer.stop()
    vc.shutdown()
    if pacer.error is not None:
        raise pacer.error


async def test_jog_teach_and_run_on_the_kuka_arm(kuka_app):
    app, programs = kuka_app
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.snapshot.connected and app.snapshot.state != "booting", "the first state event")
        await wait_for(pilot, lambda: app.in_control, "control of the controller")
        await wait_for(pilot, lambda: app.robot is not None, "the robot's description")
        assert app.robot.name == "KR 6 R700 sixx"
        assert app.title == "KR 6 R700 sixx teach pendant"
        assert (app.robot.joints[1].min, app.robot.joints[1].max) == (-190.0, 45.0)      # A2's range
        np.testing.assert_allclose(app.snapshot.joints, [0, -90, 90, 0, 90, 0], atol=0.01)   # its home
        await press(pilot, "f10")
        await wait_for(pilot, lambda: app.snapshot.servo, "servo on after F10")
        await press(pilot, "f9")
        await wait_for(pilot, lambda: app.snapshot.enabling == "enabled", "the enabling switch")
        await press(pilot, "i", "right_square_bracket", *["plus"] * 3)    # incremental 5 deg at 100 %
        await press(pilot, "f3", "ctrl+n")
        await press(pilot, *"taught", "enter")
        program = app.screen
        await wait_for(pilot, lambda: (programs / "taught.prg").exists(), "taught.prg created")
        taught = []
        for insert, (key, axis) in zip(("ctrl+g", "ctrl+l"), (("e", 3), ("w", 2))):
            await press(pilot, "f2")
            before = app.snapshot.joints[axis - 1]
            await press(pilot, key)
            await wait_for(pilot, lambda: abs(app.snapshot.joints[axis - 1] - before) > 4.9
                           and app.snapshot.state == "idle", f"J{axis} to move one 5 deg increment")
            taught.append(np.array(app.snapshot.joints))
            await press(pilot, "f3")
            lines = program.editor.document.line_count
            await press(pilot, insert)
            await wait_for(pilot, lambda: program.editor.document.line_count == lines + 2, f"{insert} to teach")
        await press(pilot, "ctrl+s")
        await wait_for(pilot, lambda: not program.dirty, "the program saved")
        saved = (programs / "taught.prg").read_text()
        assert [line.split()[:2] for line in saved.splitlines() if re.match(r"\s+MOV", line)] == \
            [["MOVJ", "P1"], ["MOVL", "P2"]]
        await press(pilot, "f2", "left_square_bracket", "left_square_bracket")  # jog away first
        before = app.snapshot.joints[0]
        await press(pilot, "q")
        await wait_for(pilot, lambda: abs(app.snapshot.joints[0] - before) > 0.05 and app.snapshot.state == "idle",
                       "J1 jogged away")
        await press(pilot, "f4", "r")
        await wait_for(pilot, lambda: app.snapshot.program_state not in ("running", "ready")
                       and app.snapshot.state == "idle"
                       and np.abs(np.array(app.snapshot.joints) - taught[-1]).max() < 0.05,
                       "the program to run to P2", timeout=60)
