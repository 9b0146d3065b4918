"""What every pendant screen shares: the status bar on top, the footer with the bindings below."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

from textual.app import ComposeResult
from textual.reactive import reactive
from textual.css.query import NoMatches
from textual.screen import Screen

from pendant.intents import Done, Failed, SendCommand
from pendant.snapshot import Snapshot
from pendant.widgets.key_bar import KeyBar
from pendant.widgets.status_bar import StatusBar

if TYPE_CHECKING:
    from pendant.app import PendantApp


class PendantScreen(Screen):
    """A mode of the pendant. Subclasses yield their body from :meth:`compose_body`.

    The app sets ``snapshot`` on the current screen for every state event it shows (reactive
    attributes down); subclasses react in :meth:`show`.
    """

    TITLE = "Pendant"

    snapshot: reactive[Snapshot] = reactive(Snapshot, init=False, repaint=False)
    in_control: reactive[bool] = reactive(True, init=False, repaint=False)
    link: reactive[str] = reactive("connected", init=False, repaint=False)

    @property
    def pendant(self) -> "PendantApp":
        return cast("PendantApp", self.app)

    def compose(self) -> ComposeResult:
        yield StatusBar(self.TITLE).data_bind(PendantScreen.snapshot, PendantScreen.in_control, PendantScreen.link)
        yield from self.compose_body()
        yield KeyBar()

    def compose_body(self) -> ComposeResult:
        yield from ()

    _body_ready = False

    def on_mount(self) -> None:
        self._body_ready = True  # the body is composed: show() may query it

    def on_screen_resume(self) -> None:
        self.in_control = self.pendant.in_control
        self.link = self.pendant.link
        self.snapshot = self.pendant.snapshot
        self._show(self.snapshot)

    def watch_snapshot(self, snap: Snapshot) -> None:
        self._show(snap)

    def _show(self, snap: Snapshot) -> None:
        if not self._body_ready:
            return
        try:
            self.show(snap)
        except NoMatches:  # the body is still being mounted: the next state will show
            pass

    def show(self, snap: Snapshot) -> None:
        """Update the body from a new state (called at the app's display rate)."""

    def send(self, name: str, *, done: str | None = None, tag: str | None = None, what: str | None = None,
             quiet: bool = False, **args: Any) -> None:
        """Ask for one controller command (an intent up to the app); ``done`` is shown when it
        worked, ``tag``: this screen gets :class:`~pendant.intents.Done` (or ``Failed``)."""
        self.post_message(SendCommand(name, args, what=what, done=done, quiet=quiet, reply_to=self if tag else None, tag=tag))

    def on_done(self, message: Done) -> None:
        """A reply this screen asked for: ``done_<tag>(data, request)`` handles it."""
        handler = getattr(self, f"done_{message.tag.replace('-', '_')}", None)
        if handler is not None:
            handler(message.data, message.request)

    def on_failed(self, message: Failed) -> None:
        handler = getattr(self, f"failed_{message.tag.replace('-', '_')}", None)
        if handler is not None:
            handler(message.error)
