"""Arc length: adaptive Simpson vs the fast table on the paper's lemniscate, u(s), feed."""

from __future__ import annotations

import numpy as np
import pytest

from controller.motion.arclength import adaptive_simpson_length
from controller.motion.lemniscate import (lemniscate_control_vertices, lemniscate_length,
                                          lemniscate_points)
from controller.motion.nurbs import NurbsCurve
from controller.motion.scurve import plan_scurve


@pytest.fixture(scope="module")
def lemniscate():
    positions, _ = lemniscate_control_vertices()
    assert positions.shape == (316, 3)
    return NurbsCurve.from_control_points(positions)


def feed_fluctuation(curve, speed, period):
    """max |ΔC| / (v T) - 1 over a constant-speed pass along the whole curve."""
    step = speed * period
    s = np.arange(0.0, curve.total_length, step)
    points = curve.evaluate(curve.param_at_length(s))
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return float(np.max(np.abs(chords / step - 1.0)))


def test_lemniscate_vertices_follow_the_paper():
    positions, rpy = lemniscate_control_vertices()
    assert np.allclose(positions[0], [0.420, 0.100, 0.715])          # P1
    assert np.allclose(positions[-1], positions[0])
    assert np.allclose(rpy[:, 0], 0) and np.allclose(np.degrees(rpy[315]), [0, 90 * 315 / 316, -90 * 315 / 316])
    assert lemniscate_length() == pytest.approx(0.52441, abs=1e-5)      # docs/robot.md: 524.41 mm
    top = lemniscate_points(np.linspace(0, 2 * np.pi, 200001))
    assert np.max(top[:, 2]) == pytest.approx(0.75036, abs=1e-5)


def test_simpson_and_table_agree_on_the_lemniscate(lemniscate):
    simpson = lemniscate.length(method="simpson", tol=1e-12)
    table = lemniscate.length()
    assert abs(simpson - table) <= 1e-9 * table
    # the curve built on the vertices is close to, but inside, the true lemniscate
    assert table == pytest.approx(lemniscate_length(), rel=1e-3)


def test_partial_lengths_agree_between_methods(lemniscate):
    rng = np.random.default_rng(4)
    for u0, u1 in rng.uniform(0, 1, (10, 2)):
        ref = adaptive_simpson_length(lemniscate, u0, u1, tol=1e-13)
        assert lemniscate.length(u0, u1) == pytest.approx(ref, rel=1e-10, abs=1e-13)


def test_inverse_map_round_trips(lemniscate):
    L = lemniscate.total_length
    s = np.linspace(0, L, 20001)
    u = lemniscate.param_at_length(s)
    assert np.all(np.diff(u) > 0) and u[0] == 0 and u[-1] == pytest.approx(1, abs=1e-15)
    assert np.max(np.abs(lemniscate.arc_length(u) - s)) <= 1e-12 * L
    uu = np.random.default_rng(1).uniform(0, 1, 5000)
    assert np.allclose(lemniscate.param_at_length(lemniscate.arc_length(uu)), uu, rtol=0, atol=1e-12)
    assert lemniscate.param_at_length(0.3 * L).shape == ()


def test_inverse_map_refuses_lengths_beyond_the_curve(lemniscate):
    with pytest.raises(ValueError, match="s must lie in"):
        lemniscate.param_at_length(np.array([0.0, 1.0]))


def test_feed_fluctuation_at_1_ms_and_4_ms(lemniscate, record_property):
    at_1ms = feed_fluctuation(lemniscate, 0.100, 0.001)
    at_4ms = feed_fluctuation(lemniscate, 0.100, 0.004)
    record_property("feed_fluctuation_1ms", at_1ms)
    record_property("feed_fluctuation_4ms", at_4ms)
    assert at_1ms <= 1e-4
    # what remains is the chord-vs-arc deficit κ² Δs² / 24, which grows 16x from 1 to 4 ms
    assert at_4ms <= 16 * max(at_1ms, 1e-9) * 1.5


def test_sampled_s_curve_feed_matches_the_profile(lemniscate):
    L = lemniscate.total_length
    profile = plan_scurve(L, 0.25, 1.0, 10.0)
    t = np.arange(0.0, profile.duration, 0.001)
    s, _, _, _ = profile.sample(t)
    points = lemniscate.evaluate(lemniscate.param_at_length(np.clip(s, 0, L)))
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    ds = np.diff(s)
    moving = ds > 1e-6
    assert np.max(np.abs(chords[moving] / ds[moving] - 1)) <= 1e-4


def test_interpolated_lemniscate_length_approaches_the_true_one():
    t = np.linspace(0, 2 * np.pi, 400)
    curve = NurbsCurve.interpolate(lemniscate_points(t))
    assert curve.length() == pytest.approx(lemniscate_length(), rel=1e-6)


def test_simpson_rejects_a_bad_tolerance(lemniscate):
    with pytest.raises(ValueError, match="tol must be > 0"):
        lemniscate.length(method="simpson", tol=0)


def test_inverse_map_where_the_speed_vanishes():
    # a control point taught three times: the cubic stops there (|C'| = 0) and turns 90 degrees
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 0, 0], [1, 1, 0], [2, 1, 0.0]])
    curve = NurbsCurve.from_control_points(points)
    L = curve.total_length
    assert L == pytest.approx(curve.length(method="simpson", tol=1e-12), rel=1e-9)
    s = np.linspace(0, L, 5001)
    u = curve.param_at_length(s)
    assert np.all(np.diff(u) >= 0)
    assert np.max(np.abs(curve.arc_length(u) - s)) <= 1e-12 * L
