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
