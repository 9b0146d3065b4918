"""The key bar at the bottom of every screen: the safety keys always, the screen's keys as room allows.

Textual's Footer lists the focused widget's, the screen's and the app's keys in that order and
cuts at the right edge, so on an 80-column terminal the E-stop and reset keys fell off. Here
the safety keys are drawn first, at the right edge, and the screen's keys fill what is left,
dropping from the end (the help screen, F1, lists every key).
"""

from __future__ import annotations

from rich.text import Text
from textual.widget import Widget

#: (key, label, style, priority) of the keys shown on every screen; the lowest priority goes
#: first when they would take more than SAFETY_SHARE of the line; Reset and E-STOP always stay
SAFETY_KEYS = (
    ("F1", "Help", "", 3),
    ("F9", "Enable", "", 1),
    ("F10", "Servo", "", 2),
    ("^R", "Reset", "bold", 9),
    ("F12", "E-STOP", "bold white on red", 10),
)
SAFETY_SHARE = 0.45
KEY_STYLE = "bold #ffa62b"


def key_text(key: str, label: str, style: str = "") -> Text:
    t = Text(" ")
    t.append(key, style=KEY_STYLE)
    t.append(" ")
    t.append(label, style=style)
    t.append(" ")
    return t


def bar_text(screen_keys: list[tuple[str, str]], width: int) -> Text:
    """One line of ``width`` cells: the screen's keys left (as many as fit), safety keys right."""
    keys = list(SAFETY_KEYS)
    while len(keys) > 2 and sum(key_text(*k[:3]).cell_len for k in keys) > SAFETY_SHARE * width:
        keys.remove(min(keys, key=lambda k: k[3]))
    right = Text().join(key_text(*k[:3]) for k in keys)
    room = width - right.cell_len - 1
    left = Text()
    for key, label in screen_keys:
        item = key_text(key, label)
        if left.cell_len + item.cell_len > room:
            break
        left.append_text(item)
    gap = max(0, width - left.cell_len - right.cell_len)
    return Text.assemble(left, " " * gap, right, no_wrap=True, overflow="crop")


class KeyBar(Widget):
    """The bottom line of a :class:`~pendant.screens.base.PendantScreen`."""

    DEFAULT_CSS = "KeyBar { dock: bottom; height: 1; background: $panel; }"

    def on_mount(self) -> None:
        self.screen.bindings_updated_signal.subscribe(self, lambda _: self.refresh())

    def on_unmount(self) -> None:
        self.screen.bindings_updated_signal.unsubscribe(self)

    def screen_keys(self) -> list[tuple[str, str]]:
        """(key as shown, label) of the shown bindings that are not the app's."""
        keys: list[tuple[str, str]] = []
        seen: set[str] = set()
        for node, binding, enabled, _ in self.screen.active_bindings.values():
            if node is self.app or not binding.show or not enabled or binding.action in seen:
                continue
            seen.add(binding.action)
            keys.append((self.app.get_key_display(binding), binding.description))
        keys.append(("^P", "Palette"))
        return keys

    def render(self) -> Text:
        return bar_text(self.screen_keys(), self.size.width)
