"""The arm as a braille wireframe, from the live joints, seen from a few fixed directions."""

from __future__ import annotations

import time

import numpy as np
from textual.reactive import reactive

from pendant.kinematics import link_points, tcp_frame
from pendant.widgets.braille import BrailleCanvas
from pendant.widgets.drawn_lines import DrawnLines, Run

# view name -> (azimuth deg about z, elevation deg): camera direction for an orthographic view
VIEWS: dict[str, tuple[float, float]] = {
    "front": (0.0, 0.0),  # looking along -x: y to the right, z up
    "side": (90.0, 0.0),  # looking along -y... x to the left
    "top": (0.0, 90.0),  # looking down z
    "iso": (35.0, 30.0),
}


def view_matrix(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """(2, 3) projection rows (screen right, screen up) for an orthographic camera."""
    az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
    right = np.array([-np.sin(az), np.cos(az), 0.0])
    toward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])  # to the camera
    up = np.cross(toward, right)
    return np.vstack([right, up])


class ArmView(DrawnLines):
    """Draws the stick figure of the arm; ``joints`` in degrees, ``dh`` from ``get_robot``."""

    DEFAULT_CSS = "ArmView { height: 1fr; min-height: 8; }"
    PERIOD = 0.2  # s between drawings while the arm moves

    joints: reactive[tuple[float, ...]] = reactive((0.0,) * 6, layout=False, repaint=False)   # see watch_joints
    view: reactive[str] = reactive("iso")

    def __init__(self, dh: np.ndarray | None = None, reach_mm: float | None = None, **kwargs) -> None:
        super().__init__(**kwargs)
        self.dh = None if dh is None else np.asarray(dh, dtype=float)
        self.reach = reach_mm or (float(np.abs(self.dh[:, [0, 2]]).sum()) if self.dh is not None else 1000.0)
        self._pending: tuple[float, ...] | None = None
        self._drawn_at = 0.0
        self._timer = None
        self._floor: tuple[tuple, BrailleCanvas] | None = None   # (what it was drawn for, the canvas)

    def show_joints(self, joints: tuple[float, ...]) -> None:
        """Draw the arm at ``joints`` (deg) if it moved visibly since the last drawing and the
        last drawing is at least ``PERIOD`` old (its own modest rate; the last pose always shows)."""
        if max((abs(a - b) for a, b in zip(joints, self.joints)), default=0.0) < 0.05:
            return
        self._pending = joints
        now = time.monotonic()
        if now - self._drawn_at >= self.PERIOD - 0.02:   # a state at the display's own pace draws at once
            self._draw_pending()
        elif self._timer is None:
            self._timer = self.set_timer(self.PERIOD - (now - self._drawn_at), self._draw_pending)

    def _draw_pending(self) -> None:
        self._timer = None
        if self._pending is not None:
            self._drawn_at = time.monotonic()
            self.joints, self._pending = self._pending, None

    def watch_joints(self) -> None:
        self.redraw()   # the rows the arm moved through, not the floor around it

    def set_robot(self, dh: np.ndarray) -> None:
        self.dh = np.asarray(dh, dtype=float)
        self.reach = float(np.abs(self.dh[:, [0, 2]]).sum())
        self.refresh()

    def draw(self, width: int, height: int) -> list[list[Run]]:
        w, h = max(width, 4), max(height, 2)
        P = view_matrix(*VIEWS.get(self.view, VIEWS["iso"]))
        # dots are 2 wide x 4 high per cell, and a cell is about twice as tall as wide: square dots
        # the window spans 1.5 reaches: a stretched arm fits, a working pose fills it
        scale = min(2 * w, 4 * h) / (1.5 * self.reach)
        cx, cy = w, 4 * h * (0.5 if self.view == "top" else 0.78)

        def project(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            uv = pts @ P.T
            return cx + uv[:, 0] * scale, cy - uv[:, 1] * scale

        key = (w, h, self.view, self.reach)
        if self._floor is None or self._floor[0] != key:   # the floor grid and the world axes: drawn once per view
            floor = BrailleCanvas(w, h)
            g = self.reach * 0.5
            for s in np.linspace(-g, g, 5):
                for a, b in (((s, -g, 0), (s, g, 0)), ((-g, s, 0), (g, s, 0))):
                    x, y = project(np.array([a, b], dtype=float))
                    floor.line(x[0], y[0], x[1], y[1], "grey37")
            for axis, color in ((0, "red"), (1, "green"), (2, "blue")):
                end = np.zeros((2, 3))
                end[1, axis] = self.reach * 0.25
                x, y = project(end)
                floor.line(x[0], y[0], x[1], y[1], color)
            self._floor = (key, floor)
        canvas = self._floor[1].copy()
        if self.dh is None:
            canvas.text(1, 0, "no link geometry (get_robot)", "yellow")
            return canvas.runs()
        q = np.asarray(self.joints, dtype=float)[: self.dh.shape[0]]
        pts = link_points(self.dh, q)
        x, y = project(pts)
        canvas.polyline(x, y, "bright_white")
        joints_x, joints_y = x[1::2], y[1::2]
        for jx, jy in zip(joints_x, joints_y):
            canvas.points(jx + np.array([-1, 0, 1, 0, 0]), jy + np.array([0, 0, 0, -1, 1]), "yellow")
        T = tcp_frame(self.dh, q)
        for axis, color in ((0, "red"), (1, "green"), (2, "blue")):
            seg = np.vstack([T[:3, 3], T[:3, 3] + T[:3, axis] * self.reach * 0.12])
            sx, sy = project(seg)
            canvas.line(sx[0], sy[0], sx[1], sy[1], color)
        canvas.text(1, 0, f"view: {self.view}", "grey70")
        return canvas.runs()
