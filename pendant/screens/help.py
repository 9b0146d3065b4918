"""Help: every key of the pendant on one page."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import VerticalScroll
from textual.widgets import Markdown

from pendant.screens.base import PendantScreen
from pendant.screens.teach_help import TEACH_HELP

HELP = """\
# SR4C teach pendant

Keyboard first, mouse welcome. The status bar shows the screen, operating mode, controller state,
override, program and line, alarm count, servo, the **enabling switch**, cycle and bus health,
and the red **E-STOP** button.

| key | everywhere |
|---|---|
| **F12** | **E-STOP** (latched; the red button does the same) |
| Ctrl+R | release the E-stop, reset faults, acknowledge alarms |
| F9 | enabling switch: hold / let go (a terminal has no key-up, so it is a toggle; the pendant keeps refreshing it while held, and the controller drops it within 0.25 s if the pendant stops) |
| F10 | servo on / off |
| F1 … F8 | Help, Jog, Program, Run, I/O, Alarms, Drives, Views |
| Ctrl+P | command palette: servo, modes, screens, run/hold/stop, Take control, Inject fault… (asks axis and fault); what moves the arm only when typed, never the E-stop (F12) |
| Ctrl+Q | quit |

| key | Jog & teach (F2) |
|---|---|
| Q/A W/S E/D R/F T/G Y/H | axis 1 … 6, plus / minus (in the joint frame J1 … J6, in world and tool X Y Z RX RY RZ) |
| J | frame: joint → world → tool |
| I | continuous ↔ incremental |
| [ ] | incremental step (0.01 … 10 mm or deg) |
| - + | jog speed (1 … 100 %) |
| P | teach the current pose as a point (new or existing) |
| L | payload: mass [kg] and centre of gravity x, y, z [mm] in the flange frame, as the controller's dynamics assume it (0 kg: none; a program's LOAD replaces it); the jog screen shows it as *load* |
| Space, Esc | stop jogging |

Continuous jog moves while the key repeats and stops within 0.2 s after the repeats stop; the
enabling switch must be held (F9) in T1 and T2.

| key | Program (F3) |
|---|---|
| Ctrl+O / Ctrl+N | open / new (programs folder of the controller) |
| Ctrl+S / Ctrl+B | save / save as |
| Ctrl+G / Ctrl+L | teach the pose as the next point and insert a MOVJ / MOVL to it below the cursor |
| Ctrl+A | select all (Home goes to the line start; Home, then Shift+End selects a line) |
| Ctrl+Z / Ctrl+Y | undo / redo |

Inside the editor the screen keys F1 … F8, F9, F10, F12 and Ctrl+R keep their meaning on every
screen: the editor's own F6 (select line) and F7 (select all) are not used (Ctrl+A selects all).

Errors of the checker are marked at their lines while you type, with the message under the editor.

| key | Run (F4) |
|---|---|
| O | load a program |
| R / L | run / run from the cursor line |
| S / H / C / X | step / hold / continue / stop |
| - + | override -10 / +10 % |
| M | operating mode T1 → T2 → AUTO |

| key | other screens |
|---|---|
| I/O (F5) | arrows move in the grid as drawn; Enter or click toggles an input; outputs are lamps |
| Alarms (F6) | A acknowledges the selected alarm, Ctrl+R resets all |
| Drives (F7) | / edits the frame filter (candump syntax `181:7FF`, `080~7FF`), Space pauses, Ctrl+L clears, Ctrl+F injects a fault on the selected axis, C sets the collision sensitivity (%) |
| Views (F8) | 1 front, 2 side, 3 top, 4 iso |
"""


class HelpScreen(PendantScreen):
    TITLE = "HELP"
    AUTO_FOCUS = "#help-body"

    def compose_body(self) -> ComposeResult:
        with VerticalScroll(id="help-body"):
            yield Markdown(HELP + TEACH_HELP)
