"""Cross-check against an independent closed form: py-opw-kinematics (Rust, OPW parameters)."""

import numpy as np
import py_opw_kinematics as opw  # in the test extra
import pytest
from scipy.spatial.transform import RigidTransform  # py-opw's pose type

# The SR4C in OPW terms (also used by tests/benchmarks/bench_ik.py), found by matching FK.
OPW_OFFSETS = (0.0, 0.0, -np.pi / 2, 0.0, -np.pi / 2, np.pi / 2)
OPW_FLIPS = (False, True, True, False, True, False)


@pytest.fixture(scope="module")
def peer(sr4c):
    a, _, d, _ = sr4c.dh.T
    model = opw.KinematicModel(a1=a[0], a2=-a[2], b=0.0, c1=d[0], c2=a[1], c3=d[3], c4=d[5],
                               offsets=OPW_OFFSETS, flip_axes=OPW_FLIPS)
    return opw.Robot(model, degrees=False)


def test_peer_fk_is_ours(sr4c, peer, random_joints):
    q = random_joints[:500]
    theirs = peer.batch_forward(q).as_matrix()
    np.testing.assert_allclose(theirs, sr4c.fk(q), atol=1e-12)


def test_our_eight_branches_are_the_peers(sr4c, peer, random_joints):
    T = sr4c.fk(random_joints[:3000])
    theirs = peer.reach(RigidTransform.from_matrix(T)).joints  # (N, 8, 6), NaN where none
    ours = sr4c.ik_all(T)
    exists = ~np.isnan(theirs).any(axis=2)
    np.testing.assert_array_equal(exists.sum(axis=1), ours.reachable.sum(axis=1))
    diff = (ours.q[:, None, :, :] - theirs[:, :, None, :] + np.pi) % (2 * np.pi) - np.pi
    gap = np.abs(diff).max(axis=3).min(axis=2)  # each peer branch against our nearest
    assert gap[exists].max() < 1e-8
