"""The seven-segment S-curve: time-optimal (vs Ruckig), within limits, exact ends, continuous."""

from __future__ import annotations

import numpy as np
import pytest

from controller.errors import ControllerError, ScurveInfeasibleError
from controller.motion.scurve import REGIMES, plan_scurve, plan_scurve_batch
from controller.motion.scurve_math import change_distance

ruckig = pytest.importorskip("ruckig")

N_CASES = 10_000


def _log_uniform(rng, lo, hi, n):
    return np.exp(rng.uniform(np.log(lo), np.log(hi), n))


@pytest.fixture(scope="module")
def rest_cases():
    """Seeded log-uniform rest-to-rest cases spanning all four regimes."""
    rng = np.random.default_rng(20261212)
    d = _log_uniform(rng, 1e-4, 10.0, N_CASES)
    v = _log_uniform(rng, 1e-2, 5.0, N_CASES)
    a = _log_uniform(rng, 1e-2, 50.0, N_CASES)
    j = _log_uniform(rng, 1e-1, 1e3, N_CASES)
    return d, v, a, j


def _ruckig_durations(d, v, a, j, v0=None, v1=None):
    inp = ruckig.InputParameter(1)
    otg = ruckig.Ruckig(1)
    traj = ruckig.Trajectory(1)
    out = np.empty(d.shape[0])
    for i in range(d.shape[0]):
        inp.current_position = [0.0]
        inp.target_position = [float(d[i])]
        if v0 is not None:
            inp.current_velocity = [float(v0[i])]
            inp.target_velocity = [float(v1[i])]
        inp.max_velocity = [float(v[i])]
        inp.max_acceleration = [float(a[i])]
        inp.max_jerk = [float(j[i])]
        assert otg.calculate(inp, traj) == ruckig.Result.Working
        out[i] = traj.duration
    return out


def test_rest_to_rest_duration_equals_ruckig_in_all_four_regimes(rest_cases):
    d, v, a, j = rest_cases
    batch = plan_scurve_batch(d, v, a, j)
    counts = np.bincount(batch.regime_index, minlength=4)
    assert np.all(counts >= 1000), dict(zip(REGIMES, counts))
    reference = _ruckig_durations(d, v, a, j)
    rel = np.abs(batch.duration - reference) / reference
    for r, name in enumerate(REGIMES):
        worst = rel[batch.regime_index == r].max()
        assert worst <= 1e-9, f"{name}: worst relative duration error {worst:.3g}"


def test_regimes_follow_the_corrected_case_conditions(rest_cases):
    d, v, a, j = rest_cases
    regime = plan_scurve_batch(d, v, a, j).regime_index
    s1 = v ** 2 / (2 * a) + v * a / (2 * j)
    s2 = a ** 3 / j ** 2
    a_lim = v >= a * a / j
    expected = np.select([a_lim & (d >= 2 * s1), ~a_lim & (d >= 2 * v * np.sqrt(v / j)),
                          a_lim & (d >= 2 * s2)], [0, 1, 2], 3)
    assert np.array_equal(regime, expected)


def _check_profiles(batch, n_grid=4001):
    """Limits on a fine grid (plus every joint), exact ends, continuity at the joints."""
    T = batch.duration
    grid = np.linspace(0.0, 1.0, n_grid)[None, :] * T[:, None]
    t = np.concatenate([grid, batch.times], axis=1)
    s, v, a, j = batch.sample(t)
    tol = 1 + 1e-9
    assert np.all(np.abs(v) <= batch.v_max[:, None] * tol)
    assert np.all(np.abs(a) <= batch.a_max[:, None] * tol)
    assert np.all(np.abs(j) <= batch.j_max[:, None] * tol)
    end_s, end_v, end_a, _ = batch.sample(T[:, None])
    assert np.all(np.abs(end_s[:, 0] - batch.distance) <= 1e-9 * np.maximum(1, np.abs(batch.distance)))
    assert np.allclose(end_v[:, 0], batch.v1, rtol=0, atol=1e-9 * batch.v_max)
    assert np.all(np.abs(end_a[:, 0]) <= 1e-9 * batch.a_max)
    start_s, start_v, _, _ = batch.sample(np.zeros((len(batch), 1)))
    assert np.all(start_s == 0) and np.allclose(start_v[:, 0], batch.v0, rtol=0, atol=1e-12)
    # continuity: just before and after each inner joint the state differs by O(δ) only
    inner = batch.times[:, 1:7]
    delta = 1e-9 * T[:, None]
    sl, vl, al, _ = batch.sample(inner - delta)
    sr, vr, ar, _ = batch.sample(inner + delta)
    slack, grow = 1e-12, 2.001 * delta      # a jump would be O(limit); smooth change is O(δ limit)
    assert np.all(np.abs(sr - sl) <= grow * batch.v_max[:, None] + slack * np.abs(batch.distance)[:, None] + 1e-15)
    assert np.all(np.abs(vr - vl) <= grow * batch.a_max[:, None] + slack * batch.v_max[:, None])
    assert np.all(np.abs(ar - al) <= grow * batch.j_max[:, None] + slack * batch.a_max[:, None])
    # the polynomials agree: v is the derivative of s, a the derivative of v (central differences)
    rng = np.random.default_rng(0)
    tm = rng.uniform(0.01, 0.99, (len(batch), 50)) * T[:, None]
    h = 1e-6 * T[:, None]
    sp, vp, _, _ = batch.sample(tm + h)
    sm, vm, _, _ = batch.sample(tm - h)
    _, v_mid, a_mid, _ = batch.sample(tm)
    assert np.allclose((sp - sm) / (2 * h), v_mid, rtol=0, atol=1e-5 * batch.v_max[:, None])
    # (a has kinks where the jerk switches: there the quotient is off by up to j_max h)
    assert np.allclose((vp - vm) / (2 * h), a_mid, rtol=0,
                       atol=1e-5 * batch.a_max[:, None] + batch.j_max[:, None] * h)


def test_rest_to_rest_limits_ends_and_continuity(rest_cases):
    d, v, a, j = (x[:400] for x in rest_cases)
    _check_profiles(plan_scurve_batch(d, v, a, j))


def test_all_ten_thousand_rest_to_rest_cases_keep_limits_ends_and_continuity(rest_cases):
    d, v, a, j = rest_cases
    for start in range(0, N_CASES, 1000):
        chunk = slice(start, start + 1000)
        _check_profiles(plan_scurve_batch(d[chunk], v[chunk], a[chunk], j[chunk]), n_grid=601)


def _moving_cases(n, seed):
    rng = np.random.default_rng(seed)
    v = _log_uniform(rng, 1e-2, 5.0, n)
    a = _log_uniform(rng, 1e-2, 50.0, n)
    j = _log_uniform(rng, 1e-1, 1e3, n)
    v0 = v * rng.uniform(0, 1, n)
    v1 = v * rng.uniform(0, 1, n)
    v0[: n // 10] = 0.0
    v1[n // 10: n // 5] = v[n // 10: n // 5]
    need, _, _ = change_distance(np.maximum(v0, v1), v0, v1, a, j)
    d = need * _log_uniform(rng, 1.0, 100.0, n)
    d[-n // 10:] = need[-n // 10:]                     # exactly the bare speed change
    return d, v, a, j, v0, v1


def test_boundary_velocities_end_at_distance_with_v1_within_limits():
    d, v, a, j, v0, v1 = _moving_cases(400, 7)
    batch = plan_scurve_batch(d, v, a, j, v0, v1)
    _check_profiles(batch)


def test_boundary_velocity_profiles_are_time_optimal_like_ruckig():
    d, v, a, j, v0, v1 = _moving_cases(2000, 8)
    batch = plan_scurve_batch(d, v, a, j, v0, v1)
    reference = _ruckig_durations(d, v, a, j, v0, v1)
    rel = (batch.duration - reference) / reference
    generic = slice(0, 1800)            # the last 10 % are exactly the bare speed change
    assert np.max(np.abs(rel[generic])) <= 1e-9
    # at that boundary Ruckig falls back to a slower profile; ours is never slower
    assert np.all(rel[1800:] <= 1e-9)


def test_one_profile_fast_path_equals_the_vectorised_planner(rest_cases):
    d, v, a, j, v0, v1 = _moving_cases(300, 12)
    cases = [(d, v, a, j, v0, v1), tuple(x[:300] for x in rest_cases) + (0.0, 0.0)]
    for d, v, a, j, v0, v1 in cases:
        batch = plan_scurve_batch(d, v, a, j, v0, v1)
        v0b, v1b = np.broadcast_to(v0, d.shape), np.broadcast_to(v1, d.shape)
        for i in range(d.shape[0]):
            one = plan_scurve(d[i], v[i], a[i], j[i], v0b[i], v1b[i])
            assert np.allclose(one.durations, batch.durations[i], rtol=1e-12, atol=1e-15 * one.duration)
            assert np.allclose(one.batch.starts[0], batch.starts[i], rtol=1e-12, atol=1e-14)
            assert one.regime == REGIMES[batch.regime_index[i]]


def test_negative_distance_mirrors_the_motion():
    fwd = plan_scurve(0.3, 0.5, 2.0, 20.0, v0=0.1, v1=0.2)
    back = plan_scurve(-0.3, 0.5, 2.0, 20.0, v0=-0.1, v1=-0.2)
    t = np.linspace(0, fwd.duration, 101)
    for x, y in zip(fwd.sample(t), back.sample(t)):
        assert np.allclose(x, -y, atol=1e-15)
    assert back.duration == fwd.duration


def test_scalar_profile_equals_its_batch_row():
    d, v, a, j, v0, v1 = _moving_cases(20, 9)
    batch = plan_scurve_batch(d, v, a, j, v0, v1)
    for i in (0, 5, 19):
        one = plan_scurve(d[i], v[i], a[i], j[i], v0[i], v1[i])
        t = np.linspace(-0.1, one.duration + 0.1, 57)
        for x, y in zip(one.sample(t), batch.sample(np.broadcast_to(t, (20, 57)))):
            assert np.allclose(x, y[i], rtol=1e-14, atol=1e-15)
        assert one.duration == batch.duration[i]
        assert batch[i].regime == one.regime


def test_samples_outside_the_profile_continue_at_the_boundary_velocity():
    p = plan_scurve(1.0, 1.0, 2.0, 5.0, v0=0.2, v1=0.4)
    s, v, a, j = p.sample(np.array([-0.5, p.duration + 0.5]))
    assert np.allclose(s, [-0.1, 1.2]) and np.allclose(v, [0.2, 0.4])
    assert np.all(a == 0) and np.all(j == 0)


def test_zero_distance_rest_to_rest_is_an_empty_profile():
    p = plan_scurve(0.0, 1.0, 1.0, 1.0)
    assert p.duration == 0.0
    s, v, a, j = p.sample(np.array([0.0, 1.0]))
    assert np.all(s == 0) and np.all(v == 0)


def test_boundary_speed_above_v_max_names_the_bound_and_the_excess():
    with pytest.raises(ScurveInfeasibleError) as err:
        plan_scurve(1.0, 0.5, 1.0, 10.0, v0=0.8)
    assert err.value.bound == "v0" and err.value.excess == pytest.approx(0.3)
    assert "v0 = 0.8" in str(err.value) and "v_max = 0.5" in str(err.value)
    assert isinstance(err.value, ControllerError)
    with pytest.raises(ScurveInfeasibleError) as err:
        plan_scurve(1.0, 0.5, 1.0, 10.0, v1=0.6)
    assert err.value.bound == "v1" and err.value.excess == pytest.approx(0.1)


def test_distance_too_short_for_the_speed_change_is_infeasible():
    need, _, _ = change_distance(np.array([1.0]), np.array([1.0]), np.array([0.0]),
                                  np.array([2.0]), np.array([10.0]))
    with pytest.raises(ScurveInfeasibleError) as err:
        plan_scurve(0.5 * need[0], 2.0, 2.0, 10.0, v0=1.0, v1=0.0)
    assert err.value.bound == "distance"
    assert err.value.limit == pytest.approx(need[0])
    assert err.value.excess == pytest.approx(0.5 * need[0])
    assert "short by" in str(err.value)
    plan_scurve(need[0], 2.0, 2.0, 10.0, v0=1.0, v1=0.0)     # exactly enough is fine
    # a shortfall at the rounding level of the caller's arithmetic is accepted (<= 1e-9)
    p = plan_scurve(need[0] * (1 - 1e-10), 2.0, 2.0, 10.0, v0=1.0, v1=0.0)
    s_end = p.sample(np.array([p.duration]))[0][0]
    assert abs(s_end - p.distance) <= 1e-9 * p.distance
    with pytest.raises(ScurveInfeasibleError):
        plan_scurve_batch([1.0, need[0] * (1 - 1e-7)], 2.0, 2.0, 10.0, v0=1.0, v1=0.0)


def test_batch_error_says_which_profile():
    with pytest.raises(ScurveInfeasibleError) as err:
        plan_scurve_batch([1.0, 1.0, 1.0], 1.0, 1.0, 1.0, v0=[0.0, 0.5, 2.0])
    assert err.value.index == 2 and str(err.value).startswith("profile 2:")


@pytest.mark.parametrize("kwargs, text", [
    (dict(distance=1.0, v_max=0.0, a_max=1.0, j_max=1.0), "v_max must be > 0"),
    (dict(distance=np.nan, v_max=1.0, a_max=1.0, j_max=1.0), "distance must be finite"),
    (dict(distance=1.0, v_max=1.0, a_max=1.0, j_max=1.0, v0=-0.5), "points against the motion"),
])
def test_bad_input_is_a_value_error_that_says_what(kwargs, text):
    with pytest.raises(ValueError, match=text):
        plan_scurve(**kwargs)


def test_stretch_reaches_the_duration_and_keeps_the_move():
    d, v, a, j, v0, v1 = _moving_cases(300, 11)
    batch = plan_scurve_batch(d, v, a, j, v0, v1)
    rng = np.random.default_rng(3)
    target = batch.duration * rng.uniform(1.0, 1.3, len(batch))
    # slow entries cannot wait forever: keep targets the boundary speeds allow
    rest = (v0 == 0) & (v1 == 0)
    target[rest] = batch.duration[rest] * rng.uniform(1.0, 20.0, rest.sum())
    feasible = []
    for i in range(len(batch)):
        try:
            batch[i].stretch(target[i])
            feasible.append(i)
        except ScurveInfeasibleError as err:
            assert err.bound == "duration" and target[i] > err.limit
    assert len(feasible) > 150
    idx = np.array(feasible)
    sub = plan_scurve_batch(d[idx], v[idx], a[idx], j[idx], v0[idx], v1[idx])
    stretched = sub.stretch(target[idx])
    assert np.allclose(stretched.duration, target[idx], rtol=1e-9)
    _check_profiles(stretched, n_grid=1001)


def test_stretch_of_a_rest_to_rest_move_any_longer_duration():
    p = plan_scurve(0.2, 0.5, 2.0, 30.0)
    for factor in (1.0, 1.001, 2.0, 50.0):
        q = p.stretch(p.duration * factor)
        assert q.duration == pytest.approx(p.duration * factor, rel=1e-12)
        s, v, _, _ = q.sample(np.array([q.duration]))
        assert s[0] == pytest.approx(0.2, abs=1e-12) and abs(v[0]) <= 1e-12


def test_stretch_shorter_than_optimal_is_refused():
    p = plan_scurve(0.2, 0.5, 2.0, 30.0)
    with pytest.raises(ValueError, match="time-optimal"):
        p.stretch(0.5 * p.duration)


def test_stretch_beyond_what_boundary_speeds_allow_raises():
    p = plan_scurve(0.05, 1.0, 1.0, 10.0, v0=0.5, v1=0.5)
    with pytest.raises(ScurveInfeasibleError) as err:
        p.stretch(100.0)
    assert err.value.bound == "duration" and err.value.limit < 100.0
    assert p.stretch(err.value.limit).duration == pytest.approx(err.value.limit, rel=1e-9)


def test_reachable_speed_is_the_largest_that_fits_the_distance():
    from controller.motion.scurve import reachable_speed, speed_change_distance
    rng = np.random.default_rng(21)
    n = 20_000
    v0 = _log_uniform(rng, 1e-3, 3.0, n) * (rng.uniform(size=n) > 0.2)
    d = _log_uniform(rng, 1e-5, 5.0, n)
    a = _log_uniform(rng, 1e-2, 50.0, n)
    j = _log_uniform(rng, 1e-1, 1e3, n)
    v = reachable_speed(v0, d, a, j)
    need = speed_change_distance(v0, v, a, j)
    assert np.all(need <= d)                                  # never promises too much
    well = (v - v0) > 1e-6 * np.maximum(v, 1e-12)             # D ~ sqrt(v - v0) amplifies ulps
    assert np.all((d - need)[well] <= 1e-9 * d[well])         # and is the largest that fits
    # feeding it to the planner is always feasible and ends there exactly
    batch = plan_scurve_batch(d, np.maximum(v, v0) * 1.01, a, j, v0, v)
    assert np.all(np.abs(batch.starts[:, 7, 0] - d) <= 1e-9 * np.maximum(d, 1e-300) + 1e-15)
    assert np.all(reachable_speed(v0, d, a, j, cap=0.5 * v) == 0.5 * v)


def test_sample_rows_evaluates_each_query_in_its_own_profile():
    d, v, a, j, v0, v1 = _moving_cases(30, 13)
    batch = plan_scurve_batch(d, v, a, j, v0, v1)
    rng = np.random.default_rng(1)
    rows = rng.integers(0, 30, 500)
    t = rng.uniform(-0.1, 1.1, 500) * batch.duration[rows]
    got = batch.sample_rows(rows, t)
    for k in (0, 17, 499):
        want = batch[rows[k]].sample(np.array([t[k]]))
        for g, w in zip(got, want):
            assert g[k] == pytest.approx(w[0], rel=1e-14, abs=1e-15)
    with pytest.raises(ValueError, match="rows must index the 30 profiles"):
        batch.sample_rows(np.array([30]), np.array([0.0]))
