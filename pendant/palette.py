"""The command palette's pendant entries (Ctrl+P): screens, servo, modes, control, program,
fault injection (one entry that asks which axis and fault).

No entry presses the E-stop: F12 and the red button in the status bar do, on every screen, as
the one red button on a vendor pendant does (an entry listed first made Ctrl+P, Enter an
E-stop); the enabling switch is F9 alone, as the switch on the back of a pendant is. What moves the arm or changes how it may move (servo, modes, run, step, continue, take control, fault injection) is found by typing its name, never listed
before a word is typed: Ctrl+P, Enter runs a harmless entry."""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable

from textual.app import SystemCommand

from pendant.app_constants import FAULT_KINDS, OPERATING_MODES, SCREEN_KEYS
from pendant.screens.dialogs import PickDialog

if TYPE_CHECKING:
    from pendant.app import PendantApp


def pendant_commands(app: "PendantApp") -> Iterable[SystemCommand]:
    """The entries in the order the palette lists them before anything is typed."""
    for key, mode, label in SCREEN_KEYS:
        yield SystemCommand(f"Screen: {label}", f"show the {label} screen ({key.upper()})", lambda m=mode: app.switch_mode(m))
    yield SystemCommand("Servo on", "enable the six drives", lambda: app.send("servo_on"), False)
    yield SystemCommand("Servo off", "disable the six drives", lambda: app.send("servo_off"), False)
    yield SystemCommand("Reset", "release the E-stop, clear faults, acknowledge alarms (Ctrl+R)", app.action_reset)
    for mode in OPERATING_MODES:
        yield SystemCommand(f"Mode {mode}", f"set the operating mode to {mode}", lambda m=mode: app.action_set_mode(m), False)
    yield SystemCommand("Take control", "become the controlling pendant (force)", app.action_take_control, False)
    for cmd, text in (("run", "run the loaded program"), ("step", "execute one instruction"), ("hold", "hold the program on its path"), ("continue", "continue a held program"), ("stop", "stop the program")):
        yield SystemCommand(f"Program: {cmd}", text, lambda c=cmd: app.send(c, **({"from_line": None} if c == "run" else {})),
                            cmd in ("hold", "stop"))
    yield SystemCommand("Inject fault…", "training aid: make one drive fail (asks which axis and which fault)", app.ask_inject_fault, False)


def ask_inject_fault(app: "PendantApp", axis: int | None = None) -> None:
    """Ask which axis (unless given) and which fault, then inject it (a training aid)."""
    def kind_chosen(chosen_axis: int, kind: str | None) -> None:
        if kind:
            app.action_inject_fault(chosen_axis, kind)

    def axis_chosen(choice: str | None) -> None:
        if choice:
            a = int(choice.split()[-1])
            app.push_screen(PickDialog(f"Inject a fault on axis {a} (training aid)", list(FAULT_KINDS)), lambda k: kind_chosen(a, k))

    if axis is None:
        app.push_screen(PickDialog("Inject a fault: which axis?", [f"axis {a}" for a in range(1, 7)]), axis_chosen)
    else:
        axis_chosen(f"axis {axis}")
