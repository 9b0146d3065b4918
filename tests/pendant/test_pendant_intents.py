"""Screens post intents; one place (pendant.operations) talks to the controller and decides what
running a program needs."""

from __future__ import annotations

import ast
from dataclasses import replace
from pathlib import Path

from pendant.operations import run_plan
from pendant.snapshot import Snapshot

from pendant_helpers import REPO, press, wait_for
from test_pendant_pilot import SIZE, ready_to_move

SIG = "PROGRAM sig\n  SET DO[{n}]=ON\nEND\n\nPOINTS\n"


async def test_run_after_the_file_changed_runs_the_file_as_it_is_now(app, programs_dir):
    """Loaded, then saved again from elsewhere (another pendant, an editor): R on the run screen
    runs the file as it is now, although the listing already shows the new text."""
    (programs_dir / "sig.prg").write_text(SIG.format(n=1))
    async with app.run_test(size=SIZE) as pilot:
        await ready_to_move(app, pilot)
        app.send("load_program", program="sig")
        await wait_for(pilot, lambda: app.snapshot.program == "sig" and app.snapshot.program_state == "ready", "sig loaded")
        (programs_dir / "sig.prg").write_text(SIG.format(n=2))
        await press(pilot, "f4")
        await wait_for(pilot, lambda: "DO[2]" in app.screen.listing.text, "the listing of the file as it is now")
        await press(pilot, "r")
        await wait_for(pilot, lambda: app.snapshot.program_state == "done", "the run done")
        assert app.snapshot.outputs[1] and not app.snapshot.outputs[0], app.snapshot.outputs[:2]


def test_the_run_plan_loads_unless_the_controller_has_the_file_as_it_is_ready():
    ready = replace(Snapshot(connected=True), program="sig", program_state="ready", state="idle")
    assert not run_plan(ready, "sig", 3, False, "text", "text").load
    assert run_plan(ready, "sig", 3, False, "new text", "text").load          # saved since the load
    assert run_plan(ready, "sig", None, False, "text", None).load             # loaded by someone else
    assert run_plan(ready, "other", None, False, "text", "text").load
    assert run_plan(replace(ready, program_state="done"), "sig", None, False, "text", "text").load
    held = replace(ready, program_state="held", state="held")
    plan = run_plan(held, "sig", None, True, "new text", "text")
    assert not plan.load and plan.command == "step"                            # a step from a hold goes on
    assert run_plan(ready, "sig", 7, False, "text", "text").args == {"from_line": 7}


def test_no_screen_or_widget_talks_to_the_controller():
    """Screens and widgets post intents: none sends a command, reaches the connection or hands
    work back with call_from_thread."""
    offenders = []
    for path in [*(REPO / "pendant" / "screens").glob("*.py"), *(REPO / "pendant" / "widgets").glob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and node.attr in ("command", "call_from_thread", "jog") \
                    and isinstance(node.value, ast.Attribute) and node.value.attr in ("connection", "app", "pendant"):
                offenders.append(f"{Path(path).name}:{node.lineno}: .{node.value.attr}.{node.attr}")
            if isinstance(node, ast.Attribute) and node.attr == "call_from_thread":
                offenders.append(f"{Path(path).name}:{node.lineno}: call_from_thread")
    assert not offenders, offenders
