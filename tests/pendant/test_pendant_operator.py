"""The operator's trust issues of issue 17, driven through the pilot against the real
in-process controller: focus, unsaved work, words, the event log, keys and dialogs."""

from __future__ import annotations

from pendant.widgets.status_bar import StatusBar

from pendant_helpers import press, wait_for

SIZE = (120, 36)


async def started(app, pilot) -> None:
    await wait_for(pilot, lambda: app.snapshot.connected and app.in_control and app.programs, "start-up")


async def test_enter_never_presses_the_estop(app):
    async with app.run_test(size=SIZE) as pilot:
        await started(app, pilot)
        await press(pilot, "f10")
        await wait_for(pilot, lambda: app.snapshot.servo, "servo on")
        button = app.screen.query_one(StatusBar).query_one("#estop-button")
        assert not button.focusable
        for key in ("f2", "f3", "f4", "f6", "f7", "f8", "f1", "f2"):
            await press(pilot, key)
            await pilot.pause(0.1)
            assert app.focused is None or app.focused.id != "estop-button", key
            await press(pilot, "enter")
            await pilot.pause(0.2)
            assert not app.snapshot.estop, f"Enter after {key} pressed the E-stop"
        assert app.snapshot.servo
        # the screen's main widget has the focus on arrival
        expected = {"f3": "editor", "f4": "listing", "f6": "alarm-table", "f7": "drive-table", "f5": "di-1"}
        for key, widget_id in expected.items():
            await press(pilot, key)
            await wait_for(pilot, lambda: app.focused is not None and app.focused.id == widget_id, f"{widget_id} focused after {key}")
        # after a dialog opened and closed, Enter still does not reach the button
        await press(pilot, "f3", "ctrl+o")
        await pilot.pause(0.2)
        await press(pilot, "escape")
        await pilot.pause(0.2)
        await press(pilot, "enter")
        await pilot.pause(0.2)
        assert not app.snapshot.estop
        await press(pilot, "f12")  # the key still presses it
        await wait_for(pilot, lambda: app.snapshot.estop, "the E-stop pressed by F12")


async def open_in_editor(app, pilot, name: str):
    await press(pilot, "f3")
    program = app.screen
    program.open(name)
    await wait_for(pilot, lambda: program.program_name == name and not program.dirty, f"{name} open")
    return program


async def type_at_end(pilot, program, text: str) -> None:
    editor = program.editor
    editor.focus()
    editor.move_cursor((editor.document.line_count - 1, 0))
    await press(pilot, *text)
    await wait_for(pilot, lambda: program.dirty, "the edit to show as unsaved")


async def test_quit_with_unsaved_edits_asks_and_saves(app, programs_dir):
    from pendant.autosave import Autosave
    from pendant.screens.dialogs import ChoiceDialog

    async with app.run_test(size=SIZE) as pilot:
        await started(app, pilot)
        program = await open_in_editor(app, pilot, "pick_place")
        await type_at_end(pilot, program, "; note one")
        await wait_for(pilot, lambda: Autosave().read("pick_place", program.program_path) is not None, "an autosave copy of the edit")
        await press(pilot, "ctrl+q")
        await wait_for(pilot, lambda: isinstance(app.screen, ChoiceDialog), "the unsaved-edits question")
        await press(pilot, "c")  # cancel: nothing lost, still running
        await wait_for(pilot, lambda: not isinstance(app.screen, ChoiceDialog), "the question closed")
        assert app.is_running and program.dirty
        await press(pilot, "ctrl+q")
        await wait_for(pilot, lambda: isinstance(app.screen, ChoiceDialog), "the question again")
        await press(pilot, "s")
        await wait_for(pilot, lambda: "; note one" in (programs_dir / "pick_place.prg").read_text(), "the edit saved")
        await wait_for(pilot, lambda: not app.is_running, "the pendant to quit after saving")
    assert Autosave().read("pick_place", program.program_path) is None


async def test_opening_another_program_asks_and_discard_drops_the_edit(app, programs_dir):
    from pendant.screens.dialogs import ChoiceDialog

    async with app.run_test(size=SIZE) as pilot:
        await started(app, pilot)
        program = await open_in_editor(app, pilot, "pick_place")
        before = (programs_dir / "pick_place.prg").read_text()
        await type_at_end(pilot, program, "; scratch")
        program._open_checked("lemniscate")
        await wait_for(pilot, lambda: isinstance(app.screen, ChoiceDialog), "the unsaved-edits question")
        await press(pilot, "d")
        await wait_for(pilot, lambda: program.program_name == "lemniscate" and not program.dirty, "lemniscate open")
        assert (programs_dir / "pick_place.prg").read_text() == before
        await type_at_end(pilot, program, "; again")
        await press(pilot, "ctrl+n")
        await wait_for(pilot, lambda: isinstance(app.screen, ChoiceDialog), "the question before a new program")
        await press(pilot, "escape")
        await wait_for(pilot, lambda: app.screen is program, "back in the editor")
        assert program.dirty and program.program_name == "lemniscate"


async def test_an_autosave_copy_survives_a_crash_and_is_offered_back(app, paced, programs_dir):
    from pendant.app import PendantApp
    from pendant.connection import Connection
    from pendant.embedded import TakingTurns
    from pendant.screens.dialogs import ChoiceDialog
    from pendant.autosave import Autosave

    async with app.run_test(size=SIZE) as pilot:
        await started(app, pilot)
        program = await open_in_editor(app, pilot, "pick_place")
        await type_at_end(pilot, program, "; survive me")
        edited = program.editor.text
        await wait_for(pilot, lambda: (Autosave().read("pick_place", program.program_path) or None) is not None
                       and Autosave().read("pick_place", program.program_path).text == edited, "the autosave copy")
    # the pendant died without saving (its process ends: nothing runs at exit); a new one starts
    controller, pacer = paced
    second = PendantApp(Connection(TakingTurns(controller.connect(), pacer), description="test controller"))
    try:
        async with second.run_test(size=SIZE) as pilot:
            await wait_for(pilot, lambda: second.snapshot.connected and second.programs, "start-up")
            # (told after the program list arrives, once the copies are read: waited for, bounded)
            await wait_for(pilot, lambda: any("pick_place" in str(n.message) for n in second._notifications),
                           "the notice of the kept copy")
            await press(pilot, "f3")
            program = second.screen
            program.open("pick_place")
            await wait_for(pilot, lambda: isinstance(second.screen, ChoiceDialog), "the offer to recover")
            await press(pilot, "r")
            await wait_for(pilot, lambda: program.editor.text == edited and program.dirty, "the edits recovered, unsaved")
    finally:
        second.connection.close()


def notes(app) -> list[str]:
    return [str(n.message) for n in app._notifications]


async def test_refusals_name_the_pendant_key(app):
    async with app.run_test(size=SIZE) as pilot:
        await started(app, pilot)
        await press(pilot, "f2", "i", "q")  # an incremental jog with the servos off
        await wait_for(pilot, lambda: any("press F10 (servo on)" in n for n in notes(app)), "the refusal naming F10")
        await press(pilot, "f10")
        await wait_for(pilot, lambda: app.snapshot.servo, "servo on")
        await press(pilot, "q")  # servo on, enabling switch not held
        await wait_for(pilot, lambda: any("hold F9" in n for n in notes(app)), "the refusal naming F9")
        assert not any("servo_on)" in n or "state=enabled" in n for n in notes(app)), notes(app)


async def test_event_log_one_clock_each_event_once_follows_the_newest(app):
    import re as _re

    from textual.widgets import RichLog

    async with app.run_test(size=SIZE) as pilot:
        await started(app, pilot)
        await press(pilot, "f10")
        await wait_for(pilot, lambda: app.snapshot.servo, "servo on")
        await press(pilot, "f4", "o")
        await pilot.pause(0.2)
        names = app.screen.choices
        await press(pilot, *["down"] * names.index("lemniscate"), "enter")
        await wait_for(pilot, lambda: app.snapshot.program == "lemniscate", "lemniscate loaded")
        app.send("inject_fault", axis=3, kind="encoder")
        await wait_for(pilot, lambda: any(a.active for a in app.snapshot.alarms), "the alarm")
        await press(pilot, "f6")
        log = app.screen.query_one("#event-log", RichLog)
        await wait_for(pilot, lambda: any("ALARM" in e.text for e in app.event_log), "the alarm in the log")
        await pilot.pause(0.3)
        texts = [e.text for e in app.event_log]
        alarm_lines = [t for t in texts if t.lower().startswith("alarm 0x7305")]
        assert len(alarm_lines) == 1, texts  # the alarm event and its log line are one entry
        assert sum("program lemniscate loaded" in t for t in texts) == 1, texts
        shown = [str(line.text) for line in log.lines]
        assert shown and all(_re.match(r"\d\d:\d\d:\d\d\.\d{3}  ", line) for line in shown), shown
        # follows the newest entry ...
        for i in range(40):
            app.log_event(1e9 + i, f"note {i}")
        await pilot.pause(0.2)
        assert log.max_scroll_y > 0 and log.scroll_y == log.max_scroll_y
        # ... unless the operator scrolled up
        log.scroll_to(y=0, animate=False)
        await pilot.pause(0.1)
        app.log_event(2e9, "one more")
        await pilot.pause(0.2)
        assert log.scroll_y == 0


async def test_editor_keys_dialogs_grid_and_palette(app):
    from textual.command import CommandList

    from pendant.screens.dialogs import PickDialog, TeachDialog
    from pendant.screens.jog import JogScreen

    async with app.run_test(size=SIZE) as pilot:
        await started(app, pilot)
        # inside the editor F6 is the alarms screen's key, Ctrl+A selects all
        program = await open_in_editor(app, pilot, "pick_place")
        program.editor.focus()
        await press(pilot, "f6")
        await wait_for(pilot, lambda: app.current_mode == "alarms", "F6 to show the alarms from inside the editor")
        await press(pilot, "f3")
        await wait_for(pilot, lambda: app.focused is program.editor, "the editor focused again")
        await press(pilot, "ctrl+a")
        assert program.editor.selected_text == program.editor.text
        # a dialog closes when its screen is left
        await press(pilot, "f2", "p")
        await wait_for(pilot, lambda: isinstance(app.screen, TeachDialog), "the teach dialog")
        await press(pilot, "f3", "f2")
        await wait_for(pilot, lambda: isinstance(app.screen, JogScreen), "the jog screen without the dialog")
        # the I/O grid: arrows move as the grid is drawn (two columns)
        await press(pilot, "f5")
        await wait_for(pilot, lambda: app.focused is not None and app.focused.id == "di-1", "DI[1] focused")
        moves = []
        for key in ("down", "right", "up", "left", "left", "down", "down"):
            await press(pilot, key)
            moves.append(app.focused.id)
        assert moves == ["di-3", "di-4", "di-2", "di-1", "di-1", "di-3", "di-5"]
        # the palette: one entry for fault injection, none for the E-stop (F12 is) nor what "stop" picks
        names = [c.title for c in app.get_system_commands(app.screen)]
        assert names.count("Inject fault…") == 1 and not any(n.startswith("Inject fault:") for n in names)
        assert not any("emergency" in n.lower() or "e-stop" in n.lower() for n in names), names
        assert len(names) < 40, names
        await press(pilot, "ctrl+p")
        await press(pilot, *"stop", gap=0.01)

        def top() -> str:
            try:
                results = app.screen.query_one(CommandList)
            except Exception:
                return ""
            if not results.option_count:
                return ""
            return str(results.get_option_at_index(results.highlighted or 0).prompt)

        await wait_for(pilot, lambda: top() != "", "palette results")
        await pilot.pause(0.3)
        assert "Emergency" not in top(), top()
        await press(pilot, "escape")
        await pilot.pause(0.1)
        app.ask_inject_fault()
        await wait_for(pilot, lambda: isinstance(app.screen, PickDialog) and "which axis" in app.screen.title_text, "the axis question")


def test_a_missing_programs_folder_is_an_error_at_start(tmp_path, capsys):
    from pendant.cli import main

    missing = tmp_path / "nonexistent"
    assert main(["--in-process", "--programs", str(missing)]) == 1
    err = capsys.readouterr().err
    assert f"programs folder {missing} does not exist" in err and "--programs" in err
    assert not missing.exists()


async def test_the_programs_folder_is_named_and_a_read_only_one_refused_in_one_line(paced, programs_dir):
    from pendant.app import PendantApp
    from pendant.connection import Connection
    from pendant.embedded import PacedLockstep, TakingTurns

    from pendant_helpers import make_controller, visible_text

    app = PendantApp(Connection(TakingTurns(paced[0].connect(), paced[1])), programs_folder=str(programs_dir))
    try:
        async with app.run_test(size=SIZE) as pilot:
            await started(app, pilot)
            await press(pilot, "f3")
            title = app.screen.query_one("#programs-title")
            await wait_for(pilot, lambda: "Programs in" in visible_text(title), "the folder in the list's title")
            assert str(programs_dir)[-12:] in visible_text(title)
            await press(pilot, "ctrl+o")
            await pilot.pause(0.2)
            assert str(programs_dir) in app.screen.title_text
    finally:
        app.connection.close()
    # a folder the controller cannot write (root may write anywhere but in /sys)
    vc = make_controller("/sys", "lockstep")
    pacer = PacedLockstep(vc)
    app = PendantApp(Connection(TakingTurns(vc.connect(), pacer)), programs_folder="/sys")
    try:
        async with app.run_test(size=SIZE) as pilot:
            await wait_for(pilot, lambda: app.snapshot.connected and app.in_control, "start-up")
            await press(pilot, "f3", "ctrl+n")
            await pilot.pause(0.2)
            await press(pilot, *"demo", "enter")
            await wait_for(pilot, lambda: any("save demo" in n for n in notes(app)), "the refused save")
            line = next(n for n in notes(app) if "save demo" in n)
            assert line.startswith("save demo: cannot write to /sys: the folder is read-only") and "\n" not in line and "bug" not in line, line
    finally:
        app.connection.close()
        pacer.stop()
        vc.shutdown()


async def test_small_terminal_keeps_safety_keys_and_the_important_fields(app):
    from pendant.widgets.key_bar import KeyBar

    from pendant_helpers import visible_text

    async with app.run_test(size=(80, 24)) as pilot:
        await started(app, pilot)
        await press(pilot, "f10")
        await wait_for(pilot, lambda: app.snapshot.servo, "servo on")
        for key in ("f1", "f2", "f3", "f4", "f5", "f6", "f7", "f8"):
            await press(pilot, key)
            await pilot.pause(0.2)
            bar = visible_text(app.screen.query_one(KeyBar))
            assert "F12 E-STOP" in bar and "^R Reset" in bar, (key, bar)
            status = visible_text(app.screen.query_one("#status-text"))
            assert " T1 " in status and "IDLE" in status and "EN RELEASED" in status, (key, status)
            assert "…" not in status.split("EN RELEASED")[0], status  # whole fields, none cut in the middle
        # the editor wraps long lines; the error panel lists every error and scrolls
        program = await open_in_editor(app, pilot, "lemniscate")
        assert program.editor.soft_wrap
        row = next(i for i, line in enumerate(program.editor.document.lines) if line.strip().startswith("WAIT"))
        program.editor.insert("".join(f"  MOVJ NOWHERE{i}\n" for i in range(8)), (row, 0))
        await wait_for(pilot, lambda: len(program.editor.errors) >= 8, "eight errors checked")
        await pilot.pause(0.2)
        box = program.query_one("#program-errors-box")
        shown = visible_text(program.query_one("#program-errors"))
        assert all(f"{row + 1 + i}:" in shown for i in range(8)), shown
        assert box.max_scroll_y > 0  # more than fits: it scrolls
        # the points table sizes its columns to its content
        table = program.query_one("#point-table")
        values = list(table.columns.values())[2]
        widest = max(len(str(table.get_cell_at((r, 2)))) for r in range(table.row_count))
        assert values.content_width >= widest
