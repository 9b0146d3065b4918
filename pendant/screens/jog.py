"""Jog & teach: readouts, jog keys per axis in joint/world/tool frames, enabling switch, teach,
the active payload (L sets it, as a vendor pendant's jogging window does)."""

from __future__ import annotations

import math
import re
from typing import Sequence

import numpy as np

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.reactive import reactive
from textual.widgets import Static

from pendant.intents import Jog as JogIntent
from pendant.screens.base import PendantScreen
from pendant.screens.dialogs import TeachDialog
from pendant.screens.load_dialog import LoadDialog, LoadInput, load_text
from pendant.snapshot import CARTESIAN_AXES, RobotInfo, Snapshot
from pendant.widgets.arm_view import ArmView
from pendant.widgets.live_text import LiveText
from pendant.widgets.readouts import CartesianReadout, JointReadout

FRAMES = ("joint", "world", "tool")
STEPS = (0.01, 0.1, 0.5, 1.0, 5.0, 10.0)  # mm or deg per incremental step
SPEEDS = (1, 5, 10, 25, 50, 75, 100)  # % of jog speed
# (plus key, minus key) per axis 1..6: the key rows of a keyboard, like a pendant's +/- pairs
AXIS_KEYS = (("q", "a"), ("w", "s"), ("e", "d"), ("r", "f"), ("t", "g"), ("y", "h"))
POINT_RE = re.compile(r"^\s*P(\d+)\s*=", re.MULTILINE)


def next_point_name(program_text: str) -> str:
    """``P<n+1>`` after the highest ``Pn`` defined in a program's text."""
    numbers = [int(n) for n in POINT_RE.findall(program_text)]
    return f"P{max(numbers, default=0) + 1}"


def jog_speed_text(frame: str, percent: int, robot: RobotInfo | None, axis: int | None = None) -> str:
    """The jog speed as the arm moves: mm/s and deg/s of the TCP in world and tool jogs, deg/s
    of the joint (the last one jogged, else the range of all) in joint jogs; the controller's
    jog speeds at 100 % (``get_robot``'s ``jog``) times ``percent``; the percentage alone
    until the controller has told them."""
    share = percent / 100.0
    jog = robot.jog if robot is not None else None
    if jog is None:
        return f"{percent} %"
    if frame != "joint":
        return f"{percent} % = {jog.linear * share:g} mm/s, {jog.angular * share:g} deg/s"
    speeds = [v * share for v in jog.joints]
    if not speeds or not all(v > 0 for v in speeds):
        return f"{percent} %"
    if axis is not None and 1 <= axis <= len(speeds):
        return f"{percent} % = J{axis} {speeds[axis - 1]:.3g} deg/s"
    return f"{percent} % = {min(speeds):.3g}-{max(speeds):.3g} deg/s"


def axis_label(frame: str, axis: int) -> str:
    return f"J{axis}" if frame == "joint" else CARTESIAN_AXES[axis - 1].upper()


class JogScreen(PendantScreen):
    """Jog the arm axis by axis; teach the pose as a point."""

    TITLE = "JOG"
    AUTO_FOCUS = ""
    BINDINGS = [
        *(
            Binding(key, f"jog({axis}, {sign})", f"{'+' if sign > 0 else '-'}{axis}", show=False)
            for axis, keys in enumerate(AXIS_KEYS, start=1)
            for key, sign in zip(keys, (1, -1))
        ),
        Binding("j", "next_frame", "Frame"),
        Binding("i", "toggle_incremental", "Cont/Incr"),
        Binding("left_square_bracket", "step(-1)", "Step-"),
        Binding("right_square_bracket", "step(1)", "Step+"),
        Binding("l", "set_load", "Load"),
        Binding("minus", "speed(-1)", "Speed-"),
        Binding("plus,equals_sign", "speed(1)", "Speed+"),
        Binding("p", "teach", "Teach"),
        Binding("space,escape", "jog_stop", "Stop", show=False),
    ]

    frame: reactive[str] = reactive("joint")
    incremental: reactive[bool] = reactive(False)
    step_index: reactive[int] = reactive(3)
    speed_index: reactive[int] = reactive(3)
    last_axis: reactive[int | None] = reactive(None)
    load: reactive[str] = reactive("none")  # the active payload as shown (from the snapshot)

    def compose_body(self) -> ComposeResult:
        with Horizontal(id="jog-body"):
            with Vertical(id="jog-readouts"):
                yield Static("Joints (drive feedback)", classes="panel-title")
                yield JointReadout(id="joint-readout")
                with Horizontal(id="jog-lower"):
                    with Vertical(id="jog-cart"):
                        yield Static("TCP in world", classes="panel-title", id="cart-title")
                        yield CartesianReadout(id="cart-readout")
                    yield ArmView(id="jog-arm")
            with Vertical(id="jog-side"):
                yield LiveText(id="enabling-indicator")
                yield Static(id="jog-settings")
                yield Static(id="jog-keys")

    def on_mount(self) -> None:
        self._render_settings()
        self.watch(self.app, "robot", self._set_robot)   # (also shows the jog speed in deg/s)

    def _set_robot(self, robot) -> None:
        self._render_settings()
        if robot is not None and robot.dh:
            self.query_one("#jog-arm", ArmView).set_robot(np.array(robot.dh))

    @property
    def step(self) -> float:
        return STEPS[self.step_index]

    @property
    def speed(self) -> int:
        return SPEEDS[self.speed_index]

    def show(self, snap: Snapshot) -> None:
        self.query_one(JointReadout).show(snap, self.pendant.robot, self.last_axis - 1 if self.frame == "joint" and self.last_axis else None)
        self.query_one(CartesianReadout).show(snap, self.shown_pose(snap))
        self.query_one("#jog-arm", ArmView).show_joints(snap.joints)
        self._render_enabling(snap)
        self.load = load_text(snap.payload) if snap.connected else "? (not connected)"

    def shown_pose(self, snap: Snapshot) -> Sequence[float] | None:
        """The pose the Cartesian readout shows (mm, deg); None: the controller's TCP in the world."""
        return None

    def _render_enabling(self, snap: Snapshot) -> None:
        held = self.pendant.enabling_held
        state = snap.enabling
        t = Text()
        t.append(" ENABLING SWITCH ", style="bold")
        t.append(f" {state.upper()} ", style="bold black on green" if state == "enabled" else ("bold white on red" if state == "panic" else "bold black on grey70"))
        t.append("\n pendant: ")
        t.append("HELD (F9 lets go)" if held else "released (F9)", style="bold green" if held else "grey70")
        t.append("\n servo: ")
        t.append("ON" if snap.servo else "OFF (F10)", style="bold green" if snap.servo else "bold yellow")
        self.query_one("#enabling-indicator", LiveText).paint(t)

    def _render_settings(self) -> None:
        table = Table(box=None, show_header=False, padding=(0, 1))
        table.add_column(style="bold")
        table.add_column()
        table.add_row("frame", Text(" ".join(f"[{f}]" if f == self.frame else f" {f} " for f in FRAMES), no_wrap=True))
        table.add_row("load", self.load)
        table.add_row("mode", "incremental" if self.incremental else "continuous")
        unit = "deg" if self.frame == "joint" else "mm/deg"
        table.add_row("step", f"{self.step:g} {unit}" + ("" if self.incremental else " (incr.)"))
        table.add_row("speed", jog_speed_text(self.frame, self.speed, self.pendant.robot, self.last_axis))
        self.query_one("#jog-settings", Static).update(table)
        keys = Table(box=None, show_header=True, padding=(0, 1), show_edge=False)
        keys.add_column("axis")
        keys.add_column("+", justify="center")
        keys.add_column("-", justify="center")
        keys.add_column("key", style="bold")
        keys.add_column("")
        others = (("J", "frame"), ("I", "cont/incr"), ("[ ]", "step"), ("- +", "speed"), ("P", "teach"), ("Space", "stop"))
        for axis, ((plus, minus), (key, what)) in enumerate(zip(AXIS_KEYS, others), start=1):
            keys.add_row(axis_label(self.frame, axis), plus.upper(), minus.upper(), key, what)
        keys.add_row("", "", "", "L", "load")
        self.query_one("#jog-keys", Static).update(keys)

    def watch_frame(self) -> None:
        if self.is_mounted:
            self._render_settings()

    watch_incremental = watch_frame
    watch_step_index = watch_frame
    watch_speed_index = watch_frame
    watch_load = watch_frame
    watch_last_axis = watch_frame

    def on_screen_suspend(self) -> None:
        self.post_message(JogIntent())

    # -- actions ----------------------------------------------------------------------------
    def action_jog(self, axis: int, sign: int) -> None:
        self.last_axis = axis
        args = {
            "frame": self.frame,
            "axis": axis if self.frame == "joint" else CARTESIAN_AXES[axis - 1],
            "direction": sign,
            "speed": float(self.speed),
        }
        if self.incremental:
            self.send("jog", mode="incremental", step=self.step, **args)
        else:
            self.post_message(JogIntent({"mode": "continuous", **args}))

    def action_jog_stop(self) -> None:
        self.post_message(JogIntent())

    def action_next_frame(self) -> None:
        self.action_jog_stop()
        self.frame = FRAMES[(FRAMES.index(self.frame) + 1) % len(FRAMES)]

    def action_toggle_incremental(self) -> None:
        self.action_jog_stop()
        self.incremental = not self.incremental

    def action_step(self, delta: int) -> None:
        self.step_index = min(len(STEPS) - 1, max(0, self.step_index + delta))

    def action_speed(self, delta: int) -> None:
        self.speed_index = min(len(SPEEDS) - 1, max(0, self.speed_index + delta))

    def action_teach(self) -> None:
        program = self.pendant.current_program or "taught"
        self._teach_program = program
        self.send("read_program", program=program, tag="teach_text", quiet=True)

    def done_teach_text(self, data: dict, _: dict) -> None:
        self._ask_teach(next_point_name(str(data.get("text", ""))))

    def failed_teach_text(self, _: str) -> None:   # a new program: its first point
        self._ask_teach(next_point_name(""))

    def _ask_teach(self, suggestion: str) -> None:
        known = self.pendant.current_program is not None
        self.app.push_screen(TeachDialog(self._teach_program, suggestion, program_known=known), self._teach_chosen)

    def _teach_chosen(self, choice: tuple[str, str] | None) -> None:
        if choice is not None:
            self.pendant.teach(*choice)

    def action_set_load(self) -> None:
        """Ask for the payload (prefilled with the active one) and send ``set_load``."""
        self.action_jog_stop()
        self.app.push_screen(LoadDialog(self.pendant.snapshot.payload), self._load_chosen)

    def _load_chosen(self, load: LoadInput | None) -> None:
        if load is None:
            return
        shown = "none" if load.mass == 0 else f"{load.mass:g} kg @ ({load.cx:g}, {load.cy:g}, {load.cz:g}) mm"
        self.send("set_load", done=f"payload set: {shown}".replace("{", "{{").replace("}", "}}"), **load.command_args())
