"""Small modal dialogs: ask for a name (program, point), pick from a list."""

from __future__ import annotations

import re
from typing import TypeVar

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, OptionList

NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

ResultT = TypeVar("ResultT")


class Dialog(ModalScreen[ResultT]):
    """A modal dialog: Escape or a button other than ``#ok`` cancels (result None); ``#ok``
    calls :meth:`_accept`, which dismisses with the dialog's result."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def _accept(self) -> None:
        self.dismiss(None)

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "ok":
            self._accept()
        else:
            self.dismiss(None)

    def action_cancel(self) -> None:
        self.dismiss(None)


class NameDialog(Dialog[str | None]):
    """Ask for one identifier-like name; Enter accepts, Escape cancels."""

    def __init__(self, title: str, value: str = "", placeholder: str = "") -> None:
        super().__init__(classes="dialog")
        self.title_text = title
        self.value = value
        self.placeholder = placeholder

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog-box"):
            yield Label(self.title_text, classes="dialog-title")
            yield Input(self.value, placeholder=self.placeholder, id="name-input")
            yield Label("", id="name-error", classes="dialog-error")
            with Horizontal(classes="dialog-buttons"):
                yield Button("OK", variant="primary", id="ok")
                yield Button("Cancel", id="cancel")

    def on_mount(self) -> None:
        self.query_one(Input).focus()

    def _accept(self) -> None:
        value = self.query_one(Input).value.strip()
        if not NAME_RE.match(value):
            self.query_one("#name-error", Label).update(
                f"{value!r} is not a name: use letters, digits and _, starting with a letter"
            )
            return
        self.dismiss(value)

    def on_input_submitted(self, _: Input.Submitted) -> None:
        self._accept()


class TeachDialog(Dialog[tuple[str, str] | None]):
    """Teach the current pose: which program's point table, which point (new or existing)."""

    def __init__(self, program: str, point: str, program_known: bool = True) -> None:
        super().__init__(classes="dialog")
        self.program = program
        self.point = point
        self.program_known = program_known   # the editor's program; else a guess the operator names first

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog-box"):
            yield Label("Teach the current pose", classes="dialog-title")
            yield Label("program")
            yield Input(self.program, id="teach-program")
            yield Label("point (a new name adds it, an existing one is replaced)")
            yield Input(self.point, id="teach-point")
            yield Label("", id="name-error", classes="dialog-error")
            with Horizontal(classes="dialog-buttons"):
                yield Button("Teach", variant="primary", id="ok")
                yield Button("Cancel", id="cancel")

    def on_mount(self) -> None:
        """Focus where the operator's answer is needed: the point of the program open in the
        editor, else the program (a name typed there never becomes a point by mistake)."""
        self.query_one("#teach-point" if self.program_known else "#teach-program", Input).focus()

    def _accept(self) -> None:
        program = self.query_one("#teach-program", Input).value.strip()
        point = self.query_one("#teach-point", Input).value.strip()
        for what, value in (("program", program), ("point", point)):
            if not NAME_RE.match(value):
                self.query_one("#name-error", Label).update(f"{what} {value!r} is not a name (letters, digits, _)")
                return
        self.dismiss((program, point))

    def on_input_submitted(self, event: Input.Submitted) -> None:
        if event.input.id == "teach-program":
            self.query_one("#teach-point", Input).focus()
        else:
            self._accept()



class PickDialog(Dialog[str | None]):
    """Pick one of a list (programs to open, fault kinds)."""

    def __init__(self, title: str, choices: list[str], empty: str = "(nothing to pick)") -> None:
        super().__init__(classes="dialog")
        self.title_text = title
        self.choices = choices
        self.empty = empty

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog-box"):
            yield Label(self.title_text, classes="dialog-title")
            if self.choices:
                yield OptionList(*self.choices, id="pick-list")
            else:
                yield Label(self.empty)

    def on_mount(self) -> None:
        for option_list in self.query(OptionList):
            option_list.highlighted = 0
            option_list.focus()

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(self.choices[event.option_index])


class ChoiceDialog(Dialog[str | None]):
    """A question with a few answers, each a button with its key (``choices``: (id, label,
    key)); Escape cancels (None). Used for unsaved edits: save / discard / cancel."""

    def __init__(self, title: str, text: str, choices: list[tuple[str, str, str]]) -> None:
        super().__init__(classes="dialog")
        self.title_text = title
        self.text = text
        self.choices = choices

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog-box"):
            yield Label(self.title_text, classes="dialog-title")
            yield Label(self.text)
            with Horizontal(classes="dialog-buttons"):
                for i, (choice_id, label, key) in enumerate(self.choices):
                    yield Button(f"{label} ({key.upper()})", id=f"choice-{choice_id}", variant="primary" if i == 0 else "default")

    def on_mount(self) -> None:
        self.query(Button).first().focus()

    def on_key(self, event) -> None:
        for choice_id, _, key in self.choices:
            if event.key == key:
                event.stop()
                self.dismiss(choice_id)
                return

    def on_button_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        self.dismiss((event.button.id or "").removeprefix("choice-") or None)


UNSAVED_CHOICES = [("save", "Save", "s"), ("discard", "Discard", "d"), ("cancel", "Cancel", "c")]


def parse_percentages(text: str) -> float | list[float]:
    """``"80"`` -> 80.0, ``"100 100 80 100 100 100"`` (or with commas) -> six values; raises
    ValueError saying which entry is wrong and what to write."""
    parts = [p for p in re.split(r"[,\s]+", text.strip()) if p]
    if len(parts) not in (1, 6):
        raise ValueError(f"{len(parts)} values: write one percentage for every axis or six (J1 to J6)")
    values = []
    for i, part in enumerate(parts, start=1):
        try:
            value = float(part.rstrip("%"))
        except ValueError:
            raise ValueError(f"value {i} {part!r} is not a number: write e.g. 80 or 100,100,80,100,100,100") from None
        if not 0.0 <= value <= 1000.0:   # also NaN and infinities
            raise ValueError(f"value {i} {part!r} is out of range: 0 (off) to 1000 %, 100 the default")
        values.append(value)
    return values[0] if len(values) == 1 else values


class PercentDialog(NameDialog):
    """Ask for one percentage or six (per axis); Enter accepts, Escape cancels."""

    def _accept(self) -> None:
        try:
            self.dismiss(parse_percentages(self.query_one(Input).value))
        except ValueError as exc:
            self.query_one("#name-error", Label).update(str(exc))
