"""Quintic and trapezoid baselines: same interface as the S-curve, within limits, exact ends."""

from __future__ import annotations

import numpy as np
import pytest

from controller.motion.baselines import (QuinticProfile, plan_quintic, plan_trapezoid)
from controller.motion.scurve import plan_scurve

LIMITS = dict(v_max=0.5, a_max=2.0, j_max=20.0)


@pytest.mark.parametrize("distance", [1e-4, 0.01, 0.3, 2.0, -0.7])
def test_quintic_is_the_shortest_within_limits(distance):
    p = plan_quintic(distance, **LIMITS)
    t = np.linspace(0, p.duration, 20001)
    s, v, a, j = p.sample(t)
    peaks = (np.abs(v).max(), np.abs(a).max(), np.abs(j).max())
    limits = (LIMITS["v_max"], LIMITS["a_max"], LIMITS["j_max"])
    assert all(x <= lim * (1 + 1e-9) for x, lim in zip(peaks, limits))
    assert any(x >= lim * (1 - 1e-6) for x, lim in zip(peaks, limits))   # one limit is active
    assert s[0] == 0 and s[-1] == pytest.approx(distance, abs=1e-15)
    assert v[0] == v[-1] == 0 and a[0] == a[-1] == 0
    assert np.allclose(p.peaks, peaks, rtol=1e-6)


def test_quintic_derivatives_are_consistent():
    p = QuinticProfile(0.4, 1.3)
    t = np.linspace(0.01, 1.29, 300)
    h = 1e-6
    s_p, v_p, a_p, _ = p.sample(t + h)
    s_m, v_m, a_m, _ = p.sample(t - h)
    _, v, a, j = p.sample(t)
    assert np.allclose((s_p - s_m) / (2 * h), v, atol=1e-8)
    assert np.allclose((v_p - v_m) / (2 * h), a, atol=1e-7)
    assert np.allclose((a_p - a_m) / (2 * h), j, atol=1e-6)


@pytest.mark.parametrize("distance", [0.01, 0.3, 2.0, -0.7])
def test_trapezoid_is_time_optimal_without_a_jerk_limit(distance):
    p = plan_trapezoid(distance, LIMITS["v_max"], LIMITS["a_max"])
    t = np.linspace(0, p.duration, 20001)
    s, v, a, _ = p.sample(t)
    assert np.abs(v).max() <= LIMITS["v_max"] * (1 + 1e-12)
    assert np.abs(a).max() <= LIMITS["a_max"] * (1 + 1e-12)
    assert s[-1] == pytest.approx(distance, abs=1e-12) and v[-1] == pytest.approx(0, abs=1e-12)
    # with a huge jerk limit the S-curve becomes the trapezoid
    sc = plan_scurve(distance, LIMITS["v_max"], LIMITS["a_max"], 1e9)
    assert sc.duration == pytest.approx(p.duration, rel=1e-7)


def test_s_curve_beats_the_quintic_and_trails_the_trapezoid():
    for d in (0.01, 0.3, 2.0):
        sc = plan_scurve(d, **LIMITS).duration
        assert plan_trapezoid(d, LIMITS["v_max"], LIMITS["a_max"]).duration <= sc
        assert sc < plan_quintic(d, **LIMITS).duration


@pytest.mark.parametrize("planner", ["quintic", "trapezoid", "scurve"])
def test_profiles_share_the_interface_and_stretch(planner):
    make = {"quintic": lambda d: plan_quintic(d, **LIMITS),
            "trapezoid": lambda d: plan_trapezoid(d, LIMITS["v_max"], LIMITS["a_max"]),
            "scurve": lambda d: plan_scurve(d, **LIMITS)}[planner]
    p = make(0.3)
    q = p.stretch(2.5 * p.duration)
    assert q.duration == pytest.approx(2.5 * p.duration, rel=1e-12)
    s, v, a, j = q.sample(np.array([0.0, q.duration / 2, q.duration]))
    assert s[0] == 0 and s[-1] == pytest.approx(0.3, abs=1e-12) and abs(v[-1]) <= 1e-12
    assert all(x.shape == (3,) for x in (s, v, a, j))
    with pytest.raises(ValueError, match="shorten|time-optimal"):
        p.stretch(0.5 * p.duration)


def test_baselines_refuse_bad_limits():
    with pytest.raises(ValueError, match="a_max must be > 0"):
        plan_quintic(1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="v_max must be > 0"):
        plan_trapezoid(1.0, float("nan"), 1.0)
