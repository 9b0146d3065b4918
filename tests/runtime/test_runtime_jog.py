"""Jogging on the robot model alone: watchdog deadline, jerk-limited ramps, guards, increments."""

import math

import numpy as np
import pytest

from controller.errors import JogError
from controller.robot import load_robot
from controller.runtime.kernel.jog import JOG_DEADLINE, ContinuousJog, JogSpec, incremental_path
from controller.runtime.kernel.operating_modes import T1_TCP_SPEED

DT = 0.004


@pytest.fixture(scope="module")
def robot():
    return load_robot("sr4c")


def jog_until_rest(robot, spec, q, refresh_until, reduced=True, limit=5.0):
    jog = ContinuousJog(robot, spec, q, 0.0, reduced)
    t, qs = 0.0, [np.array(q, float)]
    jog.fractions = [0.0]
    while t < limit and not jog.finished:
        if t <= refresh_until:
            jog.refresh(t)
        t += DT
        qs.append(jog.step(t, DT))
        jog.fractions.append(jog.fraction)
    return jog, np.array(qs)


@pytest.mark.parametrize("spec", [JogSpec("joint", 0, 1, 1.0), JogSpec("joint", 5, -1, 1.0),
                                  JogSpec("world", 0, 1, 1.0), JogSpec("tool", 2, -1, 1.0),
                                  JogSpec("world", 4, 1, 1.0)])
def test_continuous_jog_stops_within_200_ms_of_the_last_refresh(robot, spec):
    last = 0.4
    jog, qs = jog_until_rest(robot, spec, robot.home, refresh_until=last)
    assert jog.finished
    v = np.diff(qs, axis=0) / DT
    moving = np.flatnonzero(np.abs(v).max(axis=1) > 1e-12)
    assert moving.size > 50                                      # it moved while refreshed
    stop_time = (moving[-1] + 1) * DT
    assert last < stop_time <= last + JOG_DEADLINE + 1e-9
    a = np.diff(v, axis=0) / DT
    assert np.all(np.abs(a).max(axis=0) <= robot.limits.acceleration * 0.6)   # smooth start and stop
    # while refreshed it runs at full jog speed (no stutter), then ramps down
    assert min(jog.fractions[int(0.15 / DT):int(last / DT)]) == 1.0


def test_t1_caps_the_tcp_speed_of_a_joint_jog(robot):
    q = np.radians([0, -80, 60, 0, 0, 0])            # stretched out: J1 moves the TCP fastest

    def peak_tcp_speed(reduced):
        jog = ContinuousJog(robot, JogSpec("joint", 0, 1, 1.0), q, 0.0, reduced)
        jog.speed = 1.0                               # a jog speed (rad/s) fast enough to need the cap
        qs, t = [q], 0.0
        while t < 1.0:
            jog.refresh(t)
            t += DT
            qs.append(jog.step(t, DT))
        return (np.linalg.norm(np.diff(robot.fk(np.array(qs))[:, :3, 3], axis=0), axis=1) / DT).max()

    assert peak_tcp_speed(False) > 0.4
    assert 0.9 * T1_TCP_SPEED < peak_tcp_speed(True) <= T1_TCP_SPEED


def test_joint_jog_stops_before_the_limit_with_a_message(robot):
    q = robot.home.copy()
    q[2] = robot.limits.upper[2] - math.radians(3)
    jog, qs = jog_until_rest(robot, JogSpec("joint", 2, 1, 1.0), q, refresh_until=10.0)
    assert jog.finished and "J3 is at its upper limit" in jog.message
    assert qs[:, 2].max() < robot.limits.upper[2]
    with pytest.raises(JogError, match="J3 is at its upper limit"):
        ContinuousJog(robot, JogSpec("joint", 2, 1, 1.0), qs[-1], 0.0, True)
    ContinuousJog(robot, JogSpec("joint", 2, -1, 1.0), qs[-1], 0.0, True)   # the other way is fine


def test_cartesian_jog_towards_the_wrist_singularity_slows_then_stops(robot):
    q = np.radians([0, 0, 0, 0, 75, 0])               # J5 = 90 deg is the wrist singularity
    jog, qs = jog_until_rest(robot, JogSpec("tool", 3, 1, 1.0), q, refresh_until=10.0)
    assert jog.finished and "near a singularity" in jog.message
    assert 80 < math.degrees(qs[-1, 4]) < 88
    speed = np.linalg.norm(np.diff(qs, axis=0), axis=1) / DT
    assert speed[int(0.8 / DT)] < 0.5 * speed.max()    # it slowed down before stopping


def test_cartesian_jog_moves_along_the_world_axis(robot):
    _, qs = jog_until_rest(robot, JogSpec("world", 1, -1, 0.5), robot.home, refresh_until=0.3)
    T = robot.fk(qs)
    d = T[-1, :3, 3] - T[0, :3, 3]
    assert d[1] < -0.01 and abs(d[0]) < 1e-6 and abs(d[2]) < 1e-6
    np.testing.assert_allclose(T[-1, :3, :3], T[0, :3, :3], atol=1e-9)


@pytest.mark.parametrize("spec,step", [(JogSpec("joint", 3, 1, 1.0), 2.5), (JogSpec("world", 2, -1, 1.0), 7.0),
                                       (JogSpec("tool", 5, 1, 0.3), 1.0), (JogSpec("world", 0, 1, 1.0), 0.01)])
def test_incremental_jog_moves_exactly_one_step(robot, spec, step):
    t, qs = incremental_path(robot, spec, robot.home, step, DT, reduced=True)
    assert t[0] == 0 and np.allclose(np.diff(t), DT) and len(t) == len(qs)
    np.testing.assert_allclose(qs[0], robot.home, atol=1e-12)
    if spec.frame == "joint":
        assert math.degrees(qs[-1, 3] - qs[0, 3]) == pytest.approx(step)
    else:
        T0, T1 = robot.fk(qs[0]), robot.fk(qs[-1])
        if spec.axis < 3:
            d = (T1[:3, 3] - T0[:3, 3]) * 1e3
            expected = np.zeros(3)
            expected[spec.axis] = spec.direction * step
            np.testing.assert_allclose(d, expected, atol=1e-6)
        else:
            angle = math.degrees(math.acos(np.clip((np.trace(T0[:3, :3].T @ T1[:3, :3]) - 1) / 2, -1, 1)))
            assert angle == pytest.approx(step, abs=1e-6)


def test_incremental_jog_beyond_a_limit_is_refused(robot):
    q = robot.home.copy()
    q[0] = robot.limits.upper[0] - math.radians(1)
    with pytest.raises(JogError, match="J1 would leave its limits"):
        incremental_path(robot, JogSpec("joint", 0, 1, 1.0), q, 5.0, DT, True)


@pytest.mark.parametrize("spec", [JogSpec("world", 0, 1, 1.0), JogSpec("world", 2, 1, 1.0)])
def test_cartesian_jog_to_the_edge_of_the_workspace_slows_and_stops_within_limits(robot, spec):
    jog, qs = jog_until_rest(robot, spec, robot.home, refresh_until=30.0, reduced=False, limit=30.0)
    assert jog.finished and jog.message and "singular" in jog.message
    v = np.diff(qs, axis=0) / DT
    a = np.diff(v, axis=0) / DT
    assert np.all(np.abs(a).max(axis=0) <= robot.limits.acceleration)
    assert np.all(np.abs(v).max(axis=0) <= 0.25 * robot.limits.velocity + 1e-9)
    assert robot.limits.within(qs).all()
