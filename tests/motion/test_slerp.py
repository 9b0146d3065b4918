"""Slerp, Nlerp, their derivatives and the angular velocity from quaternion derivatives."""

from __future__ import annotations

import numpy as np
import pytest

from controller.motion.rotations import (angular_velocity, matrix_to_quaternion, nlerp,
                                         quaternion_distance, quaternion_multiply,
                                         quaternion_to_matrix, rotation_angle, slerp,
                                         slerp_angular_velocity, slerp_derivatives)


def _random_unit(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _axis_angle(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])


H = np.linspace(0.0, 1.0, 101)


def test_unit_norm_exact_endpoints_and_constant_angular_speed():
    rng = np.random.default_rng(0)
    for q0, q1 in zip(_random_unit(rng, 50), _random_unit(rng, 50)):
        q = slerp(q0, q1, H)
        assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
        q1s = q1 if q0 @ q1 >= 0 else -q1
        assert np.allclose(q[0], q0, rtol=0, atol=2.3e-16) and np.allclose(q[-1], q1s, rtol=0, atol=2.3e-16)
        R = quaternion_to_matrix(q)
        steps = rotation_angle(R[:-1], R[1:])
        total = quaternion_distance(q0, q1)
        assert np.allclose(steps, total / 100, rtol=1e-7, atol=1e-12)


def test_shortest_arc_takes_the_smaller_rotation():
    rng = np.random.default_rng(1)
    q0, q1 = _random_unit(rng, 200), _random_unit(rng, 200)
    total = quaternion_distance(q0, q1)
    assert np.all(total <= np.pi + 1e-15)
    mid = slerp(q0, q1, np.full(200, 0.5))
    # the midpoint lies half-way on the shorter arc, whichever sign q1 was given
    assert np.allclose(quaternion_distance(q0, mid), total / 2, atol=1e-12)
    assert np.allclose(slerp(q0, -q1, np.full(200, 0.5)), mid, atol=1e-15)
    assert np.allclose(rotation_angle(quaternion_to_matrix(q0), quaternion_to_matrix(q1)), total, atol=1e-9)


@pytest.mark.parametrize("angle", [0.0, 1e-300, 1e-15, 1e-9, 1e-6, 1e-3])
def test_no_nan_and_linear_behaviour_at_tiny_angles(angle):
    q0 = _axis_angle([1, 2, 3], 0.7)
    q1 = quaternion_multiply(q0, _axis_angle([0, 0, 1], angle))
    q = slerp(q0, q1, H)
    assert np.all(np.isfinite(q))
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    expected = quaternion_multiply(q0, np.stack([_axis_angle([0, 0, 1], h * angle) for h in H]))
    assert np.allclose(q, expected, atol=1e-15)
    d = slerp_derivatives(q0, q1, H, order=2)
    assert np.all(np.isfinite(d))


@pytest.mark.parametrize("angle", [np.pi - 1e-6, np.pi - 1e-12, np.pi])
def test_no_nan_near_half_turns_and_antipodal_quaternions(angle):
    q0 = _axis_angle([0, 1, 0], 0.3)
    q1 = quaternion_multiply(q0, _axis_angle([1, 0, 0], angle))
    q = slerp(q0, q1, H)
    assert np.all(np.isfinite(q)) and np.allclose(np.linalg.norm(q, axis=1), 1.0)
    assert quaternion_distance(q0, q1) == pytest.approx(angle, abs=1e-9)
    # antipodal: -q0 is the same rotation, so Slerp stays put
    assert np.allclose(slerp(q0, -q0, H), q0, atol=1e-15)


def test_derivatives_match_finite_differences_and_minus_theta_squared():
    rng = np.random.default_rng(2)
    q0, q1 = _random_unit(rng, 1)[0], _random_unit(rng, 1)[0]
    h = np.linspace(0.05, 0.95, 19)
    d = slerp_derivatives(q0, q1, h, order=3)
    eps = 1e-6
    for k in (1, 2, 3):
        prev_p = slerp_derivatives(q0, q1, h + eps, order=k - 1)[k - 1]
        prev_m = slerp_derivatives(q0, q1, h - eps, order=k - 1)[k - 1]
        assert np.allclose((prev_p - prev_m) / (2 * eps), d[k], atol=1e-8)
    theta = quaternion_distance(q0, q1) / 2
    assert np.allclose(d[2], -theta ** 2 * d[0], atol=1e-14)     # Formula 43's identity


def test_angular_velocity_is_constant_and_matches_rotation_matrices():
    rng = np.random.default_rng(3)
    q0, q1 = _random_unit(rng, 1)[0], _random_unit(rng, 1)[0]
    h = np.linspace(0, 1, 11)
    q, dq = slerp_derivatives(q0, q1, h, order=1)
    w = angular_velocity(q, dq)
    assert np.allclose(w, slerp_angular_velocity(q0, q1), atol=1e-13)
    assert np.linalg.norm(w[0]) == pytest.approx(quaternion_distance(q0, q1), rel=1e-12)
    # ω× = Ṙ Rᵀ from finite differences of rotation matrices
    eps = 1e-6
    Rp = quaternion_to_matrix(slerp(q0, q1, h + eps))
    Rm = quaternion_to_matrix(slerp(q0, q1, h - eps))
    W = (Rp - Rm) / (2 * eps) @ np.swapaxes(quaternion_to_matrix(q), 1, 2)
    assert np.allclose(np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1), w, atol=1e-7)
    body = angular_velocity(q, dq, frame="body")
    R = quaternion_to_matrix(q)
    assert np.allclose(np.einsum("nij,nj->ni", R, body), w, atol=1e-13)


def test_nlerp_shares_endpoints_and_path_but_not_speed():
    q0 = _axis_angle([0, 0, 1], 0.0)
    q1 = _axis_angle([0, 0, 1], 2.0)
    a, b = nlerp(q0, q1, H), slerp(q0, q1, H)
    assert np.allclose(a[[0, -1]], b[[0, -1]])
    assert np.allclose(np.linalg.norm(a, axis=1), 1.0)
    assert np.allclose(a[:, 1:3], 0.0)                              # same axis: same path
    steps = rotation_angle(quaternion_to_matrix(a[:-1]), quaternion_to_matrix(a[1:]))
    assert steps.max() / steps.min() > 1.1                          # not constant speed


def test_pairs_of_stacks_and_conversions_round_trip():
    rng = np.random.default_rng(4)
    q0, q1 = _random_unit(rng, 30), _random_unit(rng, 30)
    h = rng.uniform(0, 1, 30)
    q = slerp(q0, q1, h)
    assert q.shape == (30, 4)
    for i in (0, 17):
        assert np.allclose(q[i], slerp(q0[i], q1[i], h[i]))
    R = quaternion_to_matrix(q)
    back = matrix_to_quaternion(R)
    assert np.allclose(np.abs(np.sum(back * q, axis=1)), 1.0)


def test_bad_quaternions_are_refused():
    with pytest.raises(ValueError, match="zero quaternion"):
        slerp(np.zeros(4), np.array([1.0, 0, 0, 0]), 0.5)
    with pytest.raises(ValueError, match=r"q0 must have shape \(4.*got \(3,\)"):
        slerp(np.zeros(3), np.array([1.0, 0, 0, 0]), 0.5)
