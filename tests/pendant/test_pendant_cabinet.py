"""The pendant's own cabinet process dies (kill -9): the pendant starts it again at once from a
spare process whose imports are done, says so with an alarm, takes control and offers back the
program and the payload."""

from __future__ import annotations

import os
import signal
import time

from pendant.app import PendantApp
from pendant.processes import start_cabinet
from pendant.screens.dialogs import ChoiceDialog

from pendant_helpers import press, wait_for

SIZE = (120, 36)


async def test_a_killed_own_cabinet_is_started_again_controllable_with_program_and_payload(programs_dir):
    # the inertia-only plant: the 4 kg the pendant declares is not on the emulated arm, and under the
    # dynamics plant the collision supervision would stop the servo-on that shows the cabinet obeys
    cabinet, connection = start_cabinet(programs=str(programs_dir), cell=["--no-cell", "--plant", "inertia"])
    app = PendantApp(connection)
    try:
        async with app.run_test(size=SIZE) as pilot:
            await wait_for(pilot, lambda: app.in_control and app.snapshot.connected and app.programs, "control", timeout=40)
            app.send("set_load", mass=4.0, cx=0.0, cy=0.0, cz=60.0)
            app.send("load_program", program="lemniscate")
            await wait_for(pilot, lambda: app.snapshot.program == "lemniscate" and app.snapshot.payload is not None, "program and payload")
            await wait_for(pilot, lambda: cabinet.spare_pid is not None, "a spare made ready once the cabinet was up")
            first = cabinet.process.pid
            spare = cabinet.spare_pid
            assert spare != first
            os.kill(first, signal.SIGKILL)
            killed = time.monotonic()
            await wait_for(pilot, lambda: isinstance(app.screen, ChoiceDialog), "the offer to restore the program and payload", timeout=60)
            back = time.monotonic() - killed
            assert cabinet.process.pid == spare and cabinet.process.poll() is None   # the spare took over
            await wait_for(pilot, lambda: cabinet.spare_pid is not None, "another spare")
            assert cabinet.spare_pid not in (first, spare)
            alarms = [e.text for e in app.event_log if e.kind == "alarm"]
            assert any("started it again" in t and "signal 9" in t for t in alarms), alarms
            assert "lemniscate" in app.screen.text and "4 kg" in app.screen.text, app.screen.text
            await wait_for(pilot, lambda: app.in_control and app.snapshot.connected, "control of the new cabinet")
            await press(pilot, "r")                     # Restore
            await wait_for(pilot, lambda: app.snapshot.program == "lemniscate" and app.snapshot.payload is not None
                           and app.snapshot.payload.mass == 4.0, "program and payload back")
            await press(pilot, "f10")
            await wait_for(pilot, lambda: app.snapshot.servo, "servo on: the new cabinet obeys")
            print(f"back {back:.1f} s after the kill")  # the figure is the benchmark's; a test never asserts time
    finally:
        connection.close()
