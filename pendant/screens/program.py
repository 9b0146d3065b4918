"""Program editor: open/new/save/save as from programs/, errors as you type, teach-and-insert."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Callable

from rich.text import Text
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.reactive import reactive
from textual.timer import Timer
from textual.widgets import DataTable, OptionList, Static, TextArea

from pendant.intents import SaveProgram, TeachPoint
from pendant.operations import new_program_text
from pendant.screens.base import PendantScreen
from pendant.screens.dialogs import UNSAVED_CHOICES, ChoiceDialog, NameDialog
from pendant.screens.jog import next_point_name
from pendant.widgets.program_editor import CheckError, ProgramTextArea

CHECK_DELAY = 0.3  # s of typing pause before the checker runs
MAX_ERRORS_SHOWN = 100  # the error panel scrolls; beyond this it says how many more
AUTOSAVE_DELAY = 1.0  # s of typing pause before the unsaved text is copied to the autosave folder
POINT_LINE = re.compile(r"^\s*([A-Za-z_]\w*)\s*=\s*([A-Za-z_]\w*)\s*\(([^)]*)\)")
HEADER = re.compile(r"^(\s*PROGRAM\s+)([A-Za-z_]\w*)", re.MULTILINE | re.IGNORECASE)

INSERT_TEMPLATES = {
    "MOVJ": "MOVJ {point} VJ=20%",
    "MOVL": "MOVL {point} V=100mm/s",
}


def insertion_row(lines: list[str], cursor_row: int) -> int:
    """Where a new instruction goes: below the cursor inside the PROGRAM ... END body, else
    just before the END."""
    start = next((i for i, line in enumerate(lines) if HEADER.match(line)), None)
    if start is None:
        return min(cursor_row + 1, len(lines))
    end = next((i for i in range(start + 1, len(lines)) if re.match(r"^\s*END\s*(;.*)?$", lines[i], re.IGNORECASE)), len(lines))
    if start <= cursor_row < end:
        return cursor_row + 1
    return end


def point_rows(text: str) -> list[tuple[str, str, str]]:
    """(name, kind, values) of each point defined in the text's POINTS section."""
    rows = []
    in_points = False
    for line in text.splitlines():
        if re.match(r"^\s*POINTS\b", line, re.IGNORECASE):
            in_points = True
            continue
        if in_points:
            m = POINT_LINE.match(line)
            if m:
                rows.append((m.group(1), m.group(2).upper(), m.group(3).strip()))
    return rows


class ProgramScreen(PendantScreen):
    """Edit robot programs stored in the controller's programs folder."""

    TITLE = "PROGRAM"
    AUTO_FOCUS = "#editor"
    BINDINGS = [
        Binding("ctrl+s", "save", "Save"),
        Binding("ctrl+o", "open", "Open"),
        Binding("ctrl+n", "new", "New"),
        Binding("ctrl+b", "save_as", "Save as"),
        Binding("ctrl+g", "insert('MOVJ')", "+MOVJ here"),
        Binding("ctrl+l", "insert('MOVL')", "+MOVL here"),
    ]

    program_name: reactive[str | None] = reactive(None)
    saved_text: reactive[str] = reactive("")

    def __init__(self) -> None:
        super().__init__()
        self._check_timer: Timer | None = None
        self._autosave_timer: Timer | None = None
        self._pending_open: str | None = None
        self._after_save: dict[str, Callable[[], object] | None] = {}   # program -> what a save leads to
        self.program_path = ""  # where the controller keeps the open program (read/save reply)

    def compose_body(self) -> ComposeResult:
        with Horizontal(id="program-body"):
            with Vertical(id="program-side"):
                yield Static("Programs (Enter opens)", classes="panel-title", id="programs-title")
                yield OptionList(id="program-list")
                yield Static("Points", classes="panel-title")
                yield DataTable(id="point-table", cursor_type="row", zebra_stripes=True)
            with Vertical(id="program-main"):
                yield Static(id="program-title", classes="panel-title")
                yield ProgramTextArea(id="editor", soft_wrap=True)
                with VerticalScroll(id="program-errors-box"):
                    yield Static(id="program-errors")

    def on_mount(self) -> None:
        table = self.query_one("#point-table", DataTable)
        for label in ("point", "kind", "values"):  # each as wide as its content
            table.add_column(label, key=label)
        self.watch(self.app, "programs", self._show_programs)
        self.watch(self.app, "programs_folder", self._show_folder)
        self._update_title()
        self._show_errors([])
        if self._pending_open:
            name, self._pending_open = self._pending_open, None
            self._open(name)

    @property
    def editor(self) -> ProgramTextArea:
        return self.query_one("#editor", ProgramTextArea)

    @property
    def dirty(self) -> bool:
        return self.is_mounted and self.program_name is not None and self.editor.text != self.saved_text

    def _show_programs(self, programs: tuple[str, ...]) -> None:
        option_list = self.query_one("#program-list", OptionList)
        option_list.clear_options()
        option_list.add_options(programs)

    def _show_folder(self, folder: str) -> None:
        """The list's title names the folder it lists (long paths keep their end)."""
        title = self.query_one("#programs-title", Static)
        if not folder:
            title.update("Programs (Enter opens)")
            return
        home = str(Path.home())
        shown = "~" + folder[len(home):] if folder == home or folder.startswith(home + "/") else folder
        room = max(8, (title.size.width or 30) - len("Programs in ") - 3)
        if len(shown) > room:
            shown = "…" + shown[-(room - 1):]  # the end of a path says most
        title.update(Text(f"Programs in {shown}", no_wrap=True, overflow="ellipsis"))
        title.tooltip = folder

    def on_resize(self) -> None:
        self._show_folder(self.pendant.programs_folder)

    def _update_title(self) -> None:
        name = self.program_name or "(no program: Ctrl+O opens, Ctrl+N makes a new one)"
        mark = " ●modified" if self.dirty else ""
        self.query_one("#program-title", Static).update(Text(f"{name}.prg{mark}" if self.program_name else name, style="bold"))

    def _show_errors(self, errors: list[CheckError]) -> None:
        box = self.query_one("#program-errors", Static)
        scroller = self.query_one("#program-errors-box")
        if not errors:
            box.update(Text("✓ no errors" if self.program_name else "", style="green"))
            box.remove_class("has-errors")
            scroller.remove_class("has-errors")
            return
        box.add_class("has-errors")
        scroller.add_class("has-errors")
        t = Text(no_wrap=True, overflow="ellipsis")
        t.append(f"{len(errors)} error(s) (scroll here for all):\n" if len(errors) > 2 else "", style="bold red")
        for err in errors[:MAX_ERRORS_SHOWN]:
            t.append(err.caret() + "\n", style="red")
        if len(errors) > MAX_ERRORS_SHOWN:
            t.append(f"... and {len(errors) - MAX_ERRORS_SHOWN} more\n", style="red")
        box.update(t)

    def _show_points(self, text: str) -> None:
        table = self.query_one("#point-table", DataTable)
        table.clear()
        for name, kind, values in point_rows(text):
            table.add_row(name, kind, ",".join(v.strip() for v in values.split(",")))  # compact: the panel is narrow

    # -- open / new / save ------------------------------------------------------------------
    def open(self, name: str) -> None:
        """Load ``name`` from the programs folder into the editor."""
        if not self.is_mounted:
            self._pending_open = name
            return
        self._pending_open = None
        self._open(name)

    def _open(self, name: str) -> None:
        self.send("read_program", program=name, what=f"open {name}", tag="open")

    def done_open(self, data: dict, request: dict) -> None:
        name, path, text = str(request["program"]), str(data.get("path", "")), str(data.get("text", ""))
        self._loaded(name, text, False, path)
        kept = self.pendant.autosave.read(name, path)   # a small local file
        if kept is not None:
            self._offer_autosave(name, text, kept)

    def _loaded(self, name: str, text: str, keep_cursor: bool = False, path: str | None = None) -> None:
        cursor = self.editor.cursor_location
        self.program_name = name
        if path is not None:
            self.program_path = path
            self.pendant.note_program_path(path)
        self.saved_text = text
        self.editor.load_text(text)
        if keep_cursor:
            self.editor.move_cursor(cursor)
        self._show_points(text)
        self._update_title()
        self._schedule_check(0.0)

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        if event.option_list.id == "program-list":
            self._open_checked(str(event.option.prompt))

    def _offer_autosave(self, name: str, text: str, kept) -> None:
        """A copy of unsaved edits survived (a crash, a kill): offer it back."""
        if kept.text == text:
            self.pendant.autosave.remove(name, self.program_path)
            return

        def answered(choice: str | None) -> None:
            if choice == "recover" and self.program_name == name:
                self.editor.load_text(kept.text)
                self.app.notify(f"recovered the unsaved edits of {name}: Ctrl+S saves them", timeout=5)
            elif choice == "discard":
                self.pendant.autosave.remove(name, self.program_path)

        self.app.push_screen(
            ChoiceDialog(f"Unsaved edits of {name}.prg found", f"The pendant kept a copy from {kept.when} that was never saved.",
                         [("recover", "Recover", "r"), ("discard", "Discard", "d")]),
            answered,
        )

    def ask_unsaved(self, then: Callable[[], object], doing: str) -> None:
        """Run ``then`` now if nothing is unsaved, else after the operator chose to save
        (and the save worked) or to discard the edits; cancel runs nothing."""
        if not self.dirty:
            then()
            return
        name = self.program_name or ""

        def answered(choice: str | None) -> None:
            if choice == "save":
                self._save(name, self.editor.text, then)
            elif choice == "discard":
                self.pendant.autosave.remove(name, self.program_path)
                self.editor.load_text(self.saved_text)
                then()

        self.app.push_screen(ChoiceDialog(f"{name}.prg has unsaved edits", f"Save them before {doing}?", UNSAVED_CHOICES), answered)

    def _open_checked(self, name: str) -> None:
        def open_it() -> None:
            self.open(name)
            self.editor.focus()

        self.ask_unsaved(open_it, f"opening {name}")

    def action_open(self) -> None:
        self.pendant.pick_program("Open program", lambda n: n and self._open_checked(n))

    def action_new(self) -> None:
        def made(name: str | None) -> None:
            if not name:
                return
            if name in self.pendant.programs:
                self.app.notify(f"{name} exists: open it (Ctrl+O) or choose another name", severity="error")
                return
            self._save_as(name, new_program_text(name))

        self.ask_unsaved(lambda: self.app.push_screen(NameDialog("New program name", placeholder="e.g. pick_and_place"), made), "making a new one")

    def action_save(self) -> None:
        if self.program_name is None:
            self.action_save_as()
            return
        self._save(self.program_name, self.editor.text)

    def action_save_as(self) -> None:
        def chosen(name: str | None) -> None:
            if name:
                text = HEADER.sub(lambda m: m.group(1) + name, self.editor.text, count=1)
                self._save_as(name, text if self.program_name else new_program_text(name))

        self.app.push_screen(NameDialog("Save program as", value=self.program_name or ""), chosen)

    def _save_as(self, name: str, text: str) -> None:
        self.program_name = name
        self.editor.load_text(text)
        self._save(name, text)

    def _save(self, name: str, text: str, after: Callable[[], object] | None = None) -> None:
        """Save ``text`` as ``name``; ``after`` runs once the save worked."""
        self._after_save[name] = after
        self.post_message(SaveProgram(name, text, reply_to=self))

    def done_saved(self, data: dict, request: dict) -> None:
        name = str(request["program"])
        errors = [CheckError.from_dict(e) for e in data.get("errors", [])]
        self._saved(name, str(request["text"]), errors, str(data.get("path", "")))
        after = self._after_save.pop(name, None)
        if after is not None:
            after()

    def failed_saved(self, _: str) -> None:
        self._after_save.clear()

    def _saved(self, name: str, text: str, errors: list[CheckError], path: str = "") -> None:
        if path:
            self.program_path = path
            self.pendant.note_program_path(path)
        self.pendant.autosave.remove(name, self.program_path)
        self.saved_text = text
        self._update_title()
        self._apply_errors(text, errors)
        note = f" with {len(errors)} error(s)" if errors else ""
        self.app.notify(f"saved {name}.prg{note}", severity="warning" if errors else "information", timeout=3)

    # -- checking as you type ---------------------------------------------------------------
    def on_text_area_changed(self, event: TextArea.Changed) -> None:
        if event.text_area.id != "editor":
            return
        self._update_title()
        self._show_points(self.editor.text)
        self._schedule_check(CHECK_DELAY)
        if self._autosave_timer is not None:
            self._autosave_timer.stop()
        self._autosave_timer = self.set_timer(AUTOSAVE_DELAY, self._autosave)

    def _autosave(self) -> None:
        if self.dirty and self.program_name:
            self._write_autosave(self.program_name, self.program_path, self.editor.text)

    @work(thread=True, exclusive=True, group="autosave")
    def _write_autosave(self, name: str, where: str, text: str) -> None:
        try:
            self.pendant.autosave.write(name, where, text)
        except OSError as exc:   # (notify is thread-safe: it posts a message)
            self.app.notify(f"cannot keep an autosave copy in {self.pendant.autosave.folder}: {exc.strerror}", severity="warning")

    def _schedule_check(self, delay: float) -> None:
        if self._check_timer is not None:
            self._check_timer.stop()
        self._check_timer = self.set_timer(delay, lambda: self._check(self.editor.text))

    def _check(self, text: str) -> None:
        self.send("check_program", text=text, tag="checked", quiet=True)

    def done_checked(self, data: dict, request: dict) -> None:
        self._apply_errors(str(request["text"]), [CheckError.from_dict(e) for e in data.get("errors", [])])

    def _apply_errors(self, text: str, errors: list[CheckError]) -> None:
        if text != self.editor.text:  # typed on since: a newer check is coming
            return
        self.editor.set_errors(errors)
        self._show_errors(errors)

    # -- teach ------------------------------------------------------------------------------
    def teach(self, program: str, point: str, insert: str | None = None) -> None:
        """Store the current pose as ``point`` in ``program`` (saving the editor first if it
        holds that program), reload it, and optionally insert a motion to the point."""
        text = self.editor.text if self.is_mounted and self.program_name == program else None
        unsaved = text if text is not None and text != self.saved_text else None
        self.post_message(TeachPoint(program, point, unsaved, insert, reply_to=self))

    def done_taught(self, data: dict, request: dict) -> None:
        """The point is taught: the editor shows the file again (if it holds that program or
        none) and inserts the motion to it when asked."""
        program, point, insert = str(request["program"]), str(request["point"]), request.get("insert")
        if not (self.is_mounted and self.program_name in (program, None)):
            return
        self._loaded(program, str(data.get("text", "")), keep_cursor=True)
        if insert:
            row = insertion_row(self.editor.document.lines, self.editor.cursor_location[0])
            line = "  " + INSERT_TEMPLATES[insert].format(point=point) + "\n"
            self.editor.insert(line, (row, 0))
            self.editor.move_cursor((row, len(line) - 1))

    def action_insert(self, kind: str) -> None:
        if self.program_name is None:
            self.app.notify("open or create a program first (Ctrl+O / Ctrl+N)", severity="warning")
            return
        self.teach(self.program_name, next_point_name(self.editor.text), insert=kind)

    def watch_program_name(self) -> None:
        if self.is_mounted:
            self._update_title()
