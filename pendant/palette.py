"""The command palette's pendant entries (Ctrl+P): screens, servo, modes, control, program,
fault injection (one entry that asks which axis and fault), and the E-stop last."""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable

from textual.app import SystemCommand

from pendant.app_constants import OPERATING_MODES, SCREEN_KEYS

if TYPE_CHECKING:
    from pendant.app import PendantApp


def pendant_commands(app: "PendantApp") -> Iterable[SystemCommand]:
    """The entries in the order the palette lists them before anything is typed."""
    for key, mode, label in SCREEN_KEYS:
        yield SystemCommand(f"Screen: {label}", f"show the {label} screen ({key.upper()})", lambda m=mode: app.switch_mode(m))
    yield SystemCommand("Servo on", "enable the six drives", lambda: app.send("servo_on"))
    yield SystemCommand("Servo off", "disable the six drives", lambda: app.send("servo_off"))
    yield SystemCommand("Enabling switch", "toggle the enabling switch (F9)", app.action_toggle_enabling)
    yield SystemCommand("Reset", "release the E-stop, clear faults, acknowledge alarms (Ctrl+R)", app.action_reset)
    for mode in OPERATING_MODES:
        yield SystemCommand(f"Mode {mode}", f"set the operating mode to {mode}", lambda m=mode: app.action_set_mode(m))
    yield SystemCommand("Take control", "become the controlling pendant (force)", app.action_take_control)
    for cmd, text in (("run", "run the loaded program"), ("step", "execute one instruction"), ("hold", "hold the program on its path"), ("continue", "continue a held program"), ("stop", "stop the program")):
        yield SystemCommand(f"Program: {cmd}", text, lambda c=cmd: app.send(c, **({"from_line": None} if c == "run" else {})))
    yield SystemCommand("Inject fault…", "training aid: make one drive fail (asks which axis and which fault)", app.ask_inject_fault)
    # last, and named so that no other entry's words pick it: F12 and the red button are the E-stop
    yield SystemCommand("Emergency stop (F12)", "press the E-stop button", app.action_estop)
