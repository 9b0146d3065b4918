"""A group's path gives each pose from one evaluation of its curves: exactly the position and
orientation its pieces give one by one (lines, arcs, splines, blends between them)."""

from __future__ import annotations

import numpy as np
import pytest

from controller.motion.rotations import quaternion_to_matrix
from controller.planner import MoveC, MoveL, MoveS, Zone
from controller.planner.paths import tool_of

from planner_helpers import cart


@pytest.mark.parametrize("mode", ["control", "interpolate"])
def test_the_poses_of_a_blended_group_are_its_pieces_positions_and_orientations(
        robot, planner, q_start, mode):
    z = Zone(0.02)
    points = tuple(cart(robot, q_start, dy=40 * k, dz=30 * np.sin(k), drpy=(0, 5 * k, -4 * k))
                   for k in range(1, 8))
    reqs = [MoveL(target=cart(robot, q_start, dx=-40, drpy=(0, 0, 20)), speed=0.2, zone=z),
            MoveS(points=points, speed=0.2, zone=z, mode=mode),
            MoveC(via=cart(robot, q_start, dx=40, dy=300), target=cart(robot, q_start, dx=80, dy=250),
                  speed=0.2)]
    moves = planner.paths.build_moves(reqs, q_start, tool_of(robot, reqs[0]))
    path, _ = planner.paths.composite(moves)
    s = np.concatenate([np.random.default_rng(27).uniform(0.0, path.length, 3000),
                        path.piece_edges(), [path.length]])
    T = path.pose(s)
    k = np.clip(np.searchsorted(path.starts, s, side="right") - 1, 0, len(path.pieces) - 1)
    kinds = set()
    for i in np.unique(k):
        piece, local = path.pieces[i], s[k == i] - path.starts[i]
        np.testing.assert_array_equal(T[k == i, :3, 3], piece.position(local))
        np.testing.assert_array_equal(T[k == i, :3, :3], quaternion_to_matrix(piece.quaternion(local)))
        kinds.add(piece.kind)
    assert kinds == {"line", "spline", "arc", "blend"}
    assert np.array_equal(T[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (len(s), 1)))
    q = path.quaternion(s)                       # kept from the poses: read only
    with pytest.raises(ValueError):
        q[0, 0] = 2.0
    other = path.quaternion(s[::-1])
    np.testing.assert_array_equal(other, q[::-1])
