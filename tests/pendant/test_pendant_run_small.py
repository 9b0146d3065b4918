"""The run screen at 80x24 with cycle times: the listing keeps most of the screen, and the lines
of CALLed programs read file:line with their instruction (issue 26, item 8)."""

from __future__ import annotations

from pendant.widgets.cycle_times import CycleTimePanel, called_programs, instruction_rows

from pendant_helpers import press, visible_text, wait_for
from test_pendant_teach_tools import ready_to_move

#: a program of fourteen instructions: every one gets a row of cycle time
WAITS = "PROGRAM waits\n  MOVJ HOME VJ=50% FINE\n" + "".join(f"  WAIT 0.0{i}s\n" for i in range(1, 10)) \
    + "  SET DO[1]=ON\n  SET DO[2]=ON\n  SET DO[1]=OFF\n  MOVJ P1 VJ=50% FINE\nEND\n\nPOINTS\n" \
    + "  HOME = JOINT(0, 0, 0, 0, 30, 0)\n  P1 = JOINT(5, 0, 0, 0, 30, 0)\n"

CELL = ["PROGRAM cell", "  CALL pick", "  MOVJ HOME VJ=30% FINE", "END"]
PICK = ["PROGRAM pick", "  MOVJ ABOVE VJ=50%", "  MOVL GRASP V=100mm/s", "END"]


async def run_to_its_end(app, pilot, program: str) -> None:
    """Load ``program``, run it from the run screen (F4, R) and wait for its end."""
    await ready_to_move(app, pilot)
    app.send("load_program", program=program)
    await wait_for(pilot, lambda: app.snapshot.program == program, "the program loaded")
    await press(pilot, "f4", "r")
    await wait_for(pilot, lambda: app.snapshot.program_state == "done", "the run to its end", timeout=60)


def test_the_lines_of_a_called_program_read_file_line_with_their_instruction():
    cycle = {"last": 4.0, "per_line": [{"line": 2, "seconds": 0.5, "best": None},
                                       {"line": 3, "seconds": 1.5, "best": None, "file": "/cell/programs/pick.prg"},
                                       {"line": 3, "seconds": 2.0, "best": 2.0, "file": "/cell/programs/cell.prg"}]}
    assert called_programs(cycle, "cell") == {"pick"}
    rows = instruction_rows(cycle, CELL, program="cell", called={"pick": PICK})
    assert [r[0] for r in rows] == ["2", "3", "pick.prg:3"]
    assert rows[1][4] == "MOVJ HOME VJ=30% FINE" and rows[2][4] == "MOVL GRASP V=100mm/s"


async def test_at_80x24_the_cycle_time_panel_leaves_the_listing_most_of_the_screen(app, programs_dir):
    (programs_dir / "waits.prg").write_text(WAITS)
    async with app.run_test(size=(80, 24)) as pilot:
        await run_to_its_end(app, pilot, "waits")
        run = app.screen
        panel = run.query_one(CycleTimePanel)
        await wait_for(pilot, lambda: panel.display and "WAIT" in visible_text(panel), "the cycle-time panel")
        await pilot.pause(0.3)
        assert run.listing.size.height >= 10, f"the listing shows {run.listing.size.height} rows at 80x24"
        assert panel.size.height <= 9 and "MOVJ P1" in visible_text(panel)   # the slowest rows stay


CALLER = "PROGRAM caller\n  MOVJ HOME VJ=50% FINE\n  CALL callee\nEND\n\nPOINTS\n  HOME = JOINT(0, 0, 0, 0, 30, 0)\n"
CALLEE = "PROGRAM callee\n  MOVJ P1 VJ=50% FINE\n  WAIT 0.3s\nEND\n\nPOINTS\n  P1 = JOINT(8, 0, 0, 0, 30, 0)\n"


async def test_after_a_run_the_lines_of_the_called_program_read_its_file_and_line(app, programs_dir):
    """A program that CALLs another, run on the controller: the cycle-time panel files the
    callee's instructions under its own file (the controller's ``file`` of each row) with their
    text, and the caller's under their line alone."""
    (programs_dir / "caller.prg").write_text(CALLER)
    (programs_dir / "callee.prg").write_text(CALLEE)
    async with app.run_test(size=(100, 30)) as pilot:
        await run_to_its_end(app, pilot, "caller")
        files = {r.get("file") for r in app.snapshot.cycle_time.get("per_line", [])}
        assert "callee.prg" in files, f"the controller's rows name {files}"
        panel = app.screen.query_one(CycleTimePanel)
        await wait_for(pilot, lambda: "callee.prg:3" in visible_text(panel), "the callee's WAIT as file:line")
        lines = visible_text(panel).splitlines()
        wait = next(line for line in lines if "callee.prg:3" in line)
        move = next(line for line in lines if "callee.prg:2" in line)
        assert "WAIT 0.3s" in wait and "MOVJ P1 VJ=50% FINE" in move
        own = next(line for line in lines if "MOVJ HOME" in line)
        assert own.split()[0] == "2"   # the caller's own line: no file


LISTING = "PROGRAM p\n" + "".join(f"  WAIT 0.{i}s\n" for i in range(1, 9)) + "END\n"


async def test_the_listing_marks_the_running_line_as_a_full_redraw_would():
    """The run listing redraws only the rows of the line marked before and of the new one:
    what it shows is what a redraw of the whole listing shows, line after line."""
    from textual.app import App

    from pendant.widgets.program_editor import ProgramTextArea

    class Listing(App):
        def compose(self):
            yield ProgramTextArea(LISTING, read_only=True, soft_wrap=False)

    app = Listing()
    async with app.run_test(size=(40, 14)) as pilot:
        listing = app.query_one(ProgramTextArea)
        listing.cursor_blink = False
        pictures = []
        for line in (3, 6, None, 2):
            listing.set_current_line(line)
            await pilot.pause()
            shown = app.export_screenshot()
            listing.refresh()   # the whole listing drawn again
            await pilot.pause()
            assert app.export_screenshot() == shown, f"after marking line {line}"
            pictures.append(shown)
        assert len(set(pictures)) == 4   # each mark shows
