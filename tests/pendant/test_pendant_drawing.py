"""The braille canvas, the arm's stick figure and the frame filter (pure pendant code)."""

import numpy as np
import pytest

from pendant.kinematics import link_points, tcp_frame
from pendant.widgets.braille import BrailleCanvas
from pendant.widgets.frame_monitor import FrameFilter, format_frame

SR4C_DH = [[40, 90, 330, 0], [315, 0, 0, 90], [70, 90, 0, 0], [0, -90, 310, 0], [0, 90, 0, -90], [0, 0, 70, 90]]


def test_braille_dots_land_in_their_cells():
    canvas = BrailleCanvas(2, 1)
    canvas.points(np.array([0, 1, 3]), np.array([0, 3, 2]))
    text = canvas.render().plain
    # cell 0: dot (0,0)=0x01 and (1,3)=0x80; cell 1: dot (1,2)=0x20
    assert text == chr(0x2800 + 0x81) + chr(0x2800 + 0x20)


def test_braille_line_is_continuous_and_clipped():
    canvas = BrailleCanvas(4, 2)
    canvas.line(-10, 0, 7, 7)  # starts outside: only the visible part is drawn
    rows = [line.plain for line in canvas.to_lines()]
    assert len(rows) == 2 and all(len(r) == 4 for r in rows)
    assert all(ch != " " for ch in rows[1][2:])  # the diagonal reaches the bottom-right cells


def test_braille_rejects_empty_canvas():
    with pytest.raises(ValueError, match="0x3"):
        BrailleCanvas(0, 3)


def test_wireframe_tip_is_the_table2_pose():
    """The drawn arm ends where the paper's Table 2 says P1 is (420, 100, 715) mm."""
    q = np.array([-166.61, 29.83, 129.9, 0, 20.27, -103.39])
    pts = link_points(SR4C_DH, q)
    assert pts.shape == (14, 3)
    np.testing.assert_allclose(pts[-1], [420, 100, 715], atol=0.1)
    np.testing.assert_allclose(tcp_frame(SR4C_DH, q)[:3, 3], pts[-1], atol=1e-9)
    np.testing.assert_allclose(pts[0], 0)  # base at the origin
    np.testing.assert_allclose(pts[1], [0, 0, 330])  # up the first column


def test_wireframe_rejects_wrong_shapes():
    with pytest.raises(ValueError, match=r"\(6,\)"):
        link_points(SR4C_DH, np.zeros(5))


def test_frame_filter_like_candump():
    f = FrameFilter.parse("181:7FF, 200:700")
    assert f.passes(0x181) and f.passes(0x2AB) and not f.passes(0x182)
    inverse = FrameFilter.parse("080~7FF")
    assert not inverse.passes(0x080) and inverse.passes(0x181)
    assert FrameFilter.parse("").passes(0x7FF)
    with pytest.raises(ValueError, match="term 2 'zz'"):
        FrameFilter.parse("181,zz")


def test_frame_line_reads_like_candump():
    line = format_frame({"t": 1.5, "id": 0x181, "data": "3716000000000000", "dir": "rx"}).plain
    assert "181   [8]  37 16 00 00 00 00 00 00" in line and "1.5000" in line


def test_braille_runs_cover_each_row_once_merged_by_colour():
    """A drawing is handed to the terminal as runs of one colour: every row's runs add up to
    the canvas width, neighbours differ in colour (merged), and text written over the dots
    keeps its own colour. Seeded random drawings."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        canvas = BrailleCanvas(40, 6)
        for color in ("red", "green", "blue"):
            canvas.polyline(np.sort(rng.uniform(-5, 85, 50)), rng.uniform(-2, 26, 50), color)
        canvas.text(2, 1, "J1", "yellow")
        rows = canvas.runs()
        assert len(rows) == 6
        for r, runs in enumerate(rows):
            assert sum(len(text) for text, _ in runs) == 40
            assert all(a[1] is not b[1] for a, b in zip(runs, runs[1:]))
            assert "".join(text for text, _ in runs) == canvas.to_lines()[r].plain
        j = "".join(text for text, _ in rows[1])
        assert j[2:4] == "J1"
        styles = [style for text, style in rows[1] for _ in text]
        assert styles[2].color.name == "yellow" and styles[3] is styles[2]


def test_braille_polyline_skips_a_segment_with_a_gap():
    """A NaN sample (no value) breaks the line there: its two segments are not drawn."""
    full, gap = BrailleCanvas(10, 1), BrailleCanvas(10, 1)
    x = np.arange(0.0, 20.0, 2.0)
    y = np.full(10, 1.0)
    full.polyline(x, y)
    y[5] = np.nan
    gap.polyline(x, y)
    both, left = chr(0x2800 + 0x12), chr(0x2800 + 0x02)   # dot row 1: both columns of a cell, the left one
    assert full.render().plain == both * 9 + left
    assert gap.render().plain == both * 4 + left + " " + both * 3 + left


def test_readouts_never_show_a_negative_zero():
    """A joint at rest whose velocity noise is -0.04 deg/s reads 0.0 (the layout snapshots
    compared -0.0 against 0.0 by the noise's sign and failed now and then)."""
    from pendant.snapshot import Snapshot
    from pendant.widgets.readouts import CartesianReadout, JointReadout

    joints = JointReadout()
    joints.show(Snapshot(joints=(-0.001,) * 6, joint_velocities=(-0.04,) * 6), None)
    cartesian = CartesianReadout()
    cartesian.show(Snapshot(pose=(-0.001,) * 6, tcp_speed=-0.01))
    for text in (joints.content.plain, cartesian.content.plain):
        assert "-0.0" not in text and "0.0" in text


async def test_the_arm_and_a_plot_redrawn_row_by_row_show_what_a_full_redraw_shows():
    """A moving arm and a plot's new data redraw only the rows that changed: after each step the
    screen is what a redraw of the whole widgets shows (seeded joint steps)."""
    from textual.app import App
    from textual.containers import Horizontal

    from pendant.widgets.arm_view import ArmView
    from pendant.widgets.plot import Series, TimePlot

    class Views(App):
        CSS = "#arm { border-right: vkey red; }"

        def compose(self):
            with Horizontal():
                yield ArmView(dh=np.array(SR4C_DH, dtype=float), id="arm")
                yield TimePlot("joint position", "deg", 10.0, id="plot")

    rng = np.random.default_rng(3)
    app = Views()
    async with app.run_test(size=(70, 16)) as pilot:
        arm, plot = app.query_one(ArmView), app.query_one(TimePlot)
        q = np.array([0.0, 0.0, 0.0, 0.0, 30.0, 0.0])
        pictures = []
        for step in range(4):
            q = q + rng.uniform(-15, 15, 6)
            arm.joints = tuple(q)
            t = np.linspace(0, 1 + step, 50)
            plot.set_data(t, [Series("J1", "red", np.sin(t + step))])
            await pilot.pause()
            shown = app.export_screenshot()
            arm.refresh()
            plot.refresh()
            await pilot.pause()
            assert app.export_screenshot() == shown, f"step {step}"
            pictures.append(shown)
        assert len(set(pictures)) == 4
