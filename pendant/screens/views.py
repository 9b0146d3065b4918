"""Views: the arm as a 3D braille wireframe, and plots of the last seconds."""

from __future__ import annotations

import time

import numpy as np
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical

from pendant.screens.base import PendantScreen
from pendant.snapshot import RobotInfo, Snapshot
from pendant.widgets.arm_view import VIEWS, ArmView
from pendant.widgets.plot import SERIES_COLORS, Series, TimePlot

PLOT_SECONDS = 10.0
PLOT_PERIOD = 0.5  # s: the plots' least period (a 10-s trend moves on by 5 % a step; each drawing costs a frame)
VIEW_KEYS = tuple(VIEWS)  # 1 front, 2 side, 3 top, 4 iso


class ViewsScreen(PendantScreen):
    TITLE = "VIEWS"
    AUTO_FOCUS = ""
    BINDINGS = [
        *(Binding(str(i), f"view('{name}')", name.capitalize()) for i, name in enumerate(VIEW_KEYS, start=1)),
    ]

    def compose_body(self) -> ComposeResult:
        with Horizontal(id="views-body"):
            yield ArmView(id="arm-view")
            with Vertical(id="plots"):
                yield TimePlot("joint position", "deg", PLOT_SECONDS, id="plot-q")
                yield TimePlot("joint velocity", "deg/s", PLOT_SECONDS, id="plot-qd")
                yield TimePlot("TCP speed", "mm/s", PLOT_SECONDS, id="plot-v")

    def on_mount(self) -> None:
        self.watch(self.app, "robot", self._set_robot)

    def _set_robot(self, robot: RobotInfo | None) -> None:
        if robot is not None and robot.dh:
            self.query_one(ArmView).set_robot(np.array(robot.dh))

    def on_screen_resume(self) -> None:
        super().on_screen_resume()
        self._update_plots()      # the history at once, not at the plots' next tick

    def show(self, snap: Snapshot) -> None:
        """The arm and the plots in the same frame (one drawing of the screen, not two at
        different moments), the plots at most every PLOT_PERIOD."""
        self.query_one(ArmView).show_joints(snap.joints)
        if time.monotonic() - self._plotted_at >= PLOT_PERIOD - 0.01:
            self._update_plots()

    _plotted_at = float("-inf")   # monotonic time the plots were last given data

    def _update_plots(self) -> None:
        if not self.is_current:
            return
        self._plotted_at = time.monotonic()
        t, q, qd, v = self.pendant.connection.history.arrays(PLOT_SECONDS)
        names = [j.name for j in self.pendant.robot.joints] if self.pendant.robot else [f"J{i}" for i in range(1, 7)]
        self.query_one("#plot-q", TimePlot).set_data(t, [Series(names[i], SERIES_COLORS[i], q[:, i]) for i in range(q.shape[1])])
        self.query_one("#plot-qd", TimePlot).set_data(t, [Series(names[i], SERIES_COLORS[i], qd[:, i]) for i in range(qd.shape[1])])
        self.query_one("#plot-v", TimePlot).set_data(t, [Series("v", "bright_white", v)])

    def action_view(self, name: str) -> None:
        self.query_one(ArmView).view = name
