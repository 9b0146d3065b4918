"""The axis model: finite-bandwidth cascade, following error with speed and acceleration."""

import numpy as np
import pytest

from controller.drives.axis import AxisBank, AxisParameters

PERIOD = 0.004


def bank(robot):
    b = AxisBank([AxisParameters.of_joint(j) for j in robot.joints], PERIOD)
    b.reset(np.zeros(6))
    return b


def test_constant_speed_settles_at_the_predicted_following_error(robot):
    b = bank(robot)
    v = np.radians([90, 60, 120, 150, 150, 200])
    for k in range(1, 400):
        b.step(v * k * PERIOD, np.ones(6, bool))
    error = v * 399 * PERIOD - b.q
    predicted = [p.steady_following_error(vi) for p, vi in zip(b.params, v)]
    np.testing.assert_allclose(error, predicted, rtol=1e-6)
    np.testing.assert_allclose(b.w, v, rtol=1e-6)


def _trapezoid_errors(robot, v, a, n=300):
    """Following error of axis 1 (rad) along a trapezoidal velocity profile, and v_ref."""
    b = bank(robot)
    t = np.arange(1, n) * PERIOD
    t1 = v / a
    s = np.where(t < t1, 0.5 * a * t**2, 0.5 * v**2 / a + v * (t - t1))
    v_ref = np.minimum(a * t, v)
    errors = []
    for sk in s:
        b.step(np.full(6, sk), np.ones(6, bool))
        errors.append(sk - b.q[0])
    return np.array(errors), v_ref, b.params[0]


def test_following_error_grows_with_speed_and_acceleration(robot):
    slow, _, _ = _trapezoid_errors(robot, 1.0, 10.0)
    fast, _, _ = _trapezoid_errors(robot, 2.0, 10.0)
    assert fast.max() > 1.9 * slow.max()            # the speed term, (1 - k_ff) v / Kp

    def beyond_speed_term(a):
        errors, v_ref, p = _trapezoid_errors(robot, 1.0, a)
        return np.abs(errors - (1 - p.feedforward) * v_ref / p.position_gain).max()
    gentle, hard = beyond_speed_term(10.0), beyond_speed_term(40.0)
    assert hard > 2.0 * gentle > 0                  # what acceleration adds on top


def test_torque_follows_inertia_times_acceleration(robot):
    b = bank(robot)
    a = 10.0
    for k in range(1, 60):
        b.step(np.full(6, 0.5 * a * (k * PERIOD) ** 2), np.ones(6, bool))
    expected = [p.inertia * a / p.gear_ratio for p in b.params]
    np.testing.assert_allclose(b.torque, expected, rtol=0.02)
    assert not b.saturated.any()


def test_a_step_saturates_the_torque_at_its_peak(robot):
    b = bank(robot)
    b.step(np.full(6, 0.5), np.ones(6, bool))
    assert b.saturated.all()
    peak = np.array([j.drive.peak_torque for j in robot.joints])
    assert np.all(np.abs(b.torque) <= peak + 1e-9)
    assert np.all(b.q < 0.5)


def test_unpowered_axes_stand_still(robot):
    b = bank(robot)
    b.step(np.full(6, 0.3), np.zeros(6, bool))
    assert np.all(b.q == 0) and np.all(b.torque == 0)


def test_bad_period_is_refused(robot):
    with pytest.raises(ValueError, match="positive"):
        AxisBank([AxisParameters.of_joint(j) for j in robot.joints], 0.0)


def _stand(b, target, steps):
    for _ in range(steps):
        b.step(target, np.ones(6, bool))


def test_an_axis_standing_at_its_target_comes_to_rest_exactly_and_still_answers(robot):
    """At rest a step repeats its last answer (the state is a fixed point): the answer is the
    one a bank starting from that state computes, and a new target or a state changed in place
    moves the axes again."""
    b = bank(robot)
    target = np.radians([10, -5, 20, 0, 30, -15])
    b.step(target, np.ones(6, bool))       # a step: the loops saturate, then settle
    _stand(b, target, 400)
    rest = [a.copy() for a in (b.q, b.w, b.z, b.r)]
    _stand(b, target, 3)
    for before, after in zip(rest, (b.q, b.w, b.z, b.r)):
        np.testing.assert_array_equal(before, after)          # standing still, bit for bit

    fresh = bank(robot)                                        # the same state, never stepped
    fresh.q, fresh.w, fresh.z, fresh.r = (a.copy() for a in rest)
    fresh.step(target, np.ones(6, bool))
    b.step(target, np.ones(6, bool))
    for a, c in zip((b.q, b.w, b.z, b.r, b.torque, b.saturated),
                    (fresh.q, fresh.w, fresh.z, fresh.r, fresh.torque, fresh.saturated)):
        np.testing.assert_array_equal(a, c)

    moved = target + np.radians(1.0)
    b.step(moved, np.ones(6, bool))
    assert np.all(np.abs(b.w) > 0)                             # a new target: the axes move
    _stand(b, moved, 400)
    b.q[2] += 0.01                                             # pushed in place (as a drive's
    b.step(moved, np.ones(6, bool))                            # hold does): the loop answers
    assert b.w[2] < 0 and abs(b.q[2] - moved[2]) < 0.01
