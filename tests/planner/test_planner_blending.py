"""Continuous motion: zones blend corners without stopping, inside the zone; FINE stops."""

from __future__ import annotations

import numpy as np
import pytest

from controller.planner import FINE, MoveC, MoveL, MoveS, Zone

from planner_helpers import assert_at, assert_within_limits, cart


def _distance_to_segment(p, a, b):
    ab = b - a
    h = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + h[:, None] * ab), axis=1)


@pytest.mark.parametrize("zone_mm", [5.0, 20.0])
def test_blended_corners_never_stop_and_stay_in_zone(robot, planner, q_start, zone_mm):
    a = cart(robot, q_start, dy=80, name="A")
    b = cart(robot, q_start, dy=80, dz=80, drpy=(0, 10, 0), name="B")
    c = cart(robot, q_start, dy=0, dz=80, name="C")
    z = Zone(zone_mm * 1e-3)
    reqs = [MoveL(target=a, speed=0.2, zone=z), MoveL(target=b, speed=0.2, zone=z),
            MoveL(target=c, speed=0.2, zone=FINE)]
    traj = planner.plan(reqs, q_start)
    assert_at(traj, robot, c.pose)
    assert_within_limits(traj, robot, tcp_cap=0.2)
    p = robot.fk(traj.q)[:, :3, 3]
    p0 = p[0]
    corners = [a.pose[:3, 3], b.pose[:3, 3]]
    legs = [(p0, corners[0]), (corners[0], corners[1]), (corners[1], c.pose[:3, 3])]
    off = np.min([_distance_to_segment(p, *leg) for leg in legs], axis=0)
    near = np.min([np.linalg.norm(p - k, axis=1) for k in corners], axis=0)
    blended = off > 1e-6
    assert blended.any(), "the corners were not blended"
    assert np.all(near[blended] <= zone_mm * 1e-3 * (1 + 1e-9)), "left the zone"
    # never stops between the start and the end, least of all at the corners (a tight zone
    # slows the corner down: curvature and joint limits, but never to zero)
    speed = traj.tcp_speed
    moving = np.nonzero(speed > 0.02)[0]
    assert speed[moving[0]:moving[-1]].min() > 0.02
    for k in corners:
        i = int(np.argmin(np.linalg.norm(p - k, axis=1)))
        assert speed[i] > 0.02
    # the samples are attributed to the instruction being executed
    assert list(np.unique(traj.move)) == [0, 1, 2]


def test_blend_acceleration_is_continuous(robot, planner, q_start):
    a = cart(robot, q_start, dy=80)
    b = cart(robot, q_start, dy=80, dz=80)
    traj = planner.plan([MoveL(target=a, speed=0.2, zone=Zone(0.02)), MoveL(target=b, speed=0.2)],
                        q_start)
    # joint jerk (third differences) bounded by the robot's jerk limits: no acceleration steps
    assert np.all(np.max(np.abs(traj.jerk), axis=0) <= robot.limits.jerk)
    acc_tcp = np.diff(traj.tcp[:, :3, 3], 2, axis=0) / planner.period ** 2
    step = np.linalg.norm(np.diff(acc_tcp, axis=0), axis=1)
    assert step.max() <= planner.tcp_jerk * planner.period * 1.5


def test_fine_stops_exactly_at_the_point(robot, planner, q_start):
    a = cart(robot, q_start, dy=80)
    b = cart(robot, q_start, dy=80, dz=80)
    traj = planner.plan([MoveL(target=a, speed=0.2, zone=FINE), MoveL(target=b, speed=0.2)], q_start)
    p = robot.fk(traj.q)[:, :3, 3]
    i = int(np.argmin(np.linalg.norm(p - a.pose[:3, 3], axis=1)))
    assert np.linalg.norm(p[i] - a.pose[:3, 3]) <= 1e-6
    assert np.max(np.abs(traj.qd[i])) < 1e-2
    # the two moves are two chunks: the first ends at rest at A
    chunks = list(planner.iter_plan([MoveL(target=a, speed=0.2, zone=FINE),
                                     MoveL(target=b, speed=0.2)], q_start))
    assert len(chunks) == 2
    assert np.allclose(chunks[0].q[-1], chunks[1].q[0])


def test_blend_between_line_arc_and_spline(robot, planner, q_start):
    a = cart(robot, q_start, dy=60)
    via = cart(robot, q_start, dy=90, dz=30)
    b = cart(robot, q_start, dy=60, dz=60)
    s_pts = tuple(cart(robot, q_start, dy=60 - 20 * k, dz=60 + 10 * (k % 2)) for k in range(1, 5))
    reqs = [MoveL(target=a, speed=0.15, zone=Zone(0.01)),
            MoveC(via=via, target=b, speed=0.15, zone=Zone(0.01)),
            MoveS(points=s_pts, speed=0.15)]
    traj = planner.plan(reqs, q_start)
    assert_at(traj, robot, s_pts[-1].pose)
    assert_within_limits(traj, robot, tcp_cap=0.15)
    speed = traj.tcp_speed
    moving = np.nonzero(speed > 0.03)[0]
    assert speed[moving[0]:moving[-1]].min() > 0.03
    p = robot.fk(traj.q)[:, :3, 3]
    for k in (a, b):
        d = np.linalg.norm(p - k.pose[:3, 3], axis=1)
        assert d.min() <= 0.01 + 1e-9


@pytest.mark.parametrize("kinds", ["JJ", "JL", "LJ"])
def test_zone_at_a_joint_move_blends_in_joint_space(robot, planner, q_start, kinds):
    from controller.planner import MoveJ
    a = cart(robot, q_start, dy=120, name="A")
    b = cart(robot, q_start, dy=120, dz=120, name="B")
    z = Zone(0.03)

    def move(kind, tgt, zone):
        return MoveJ(target=tgt, velocity=0.3, zone=zone) if kind == "J" else \
            MoveL(target=tgt, speed=0.3, zone=zone)

    reqs = [move(kinds[0], a, z), move(kinds[1], b, FINE)]
    traj = planner.plan(reqs, q_start)
    stop = planner.plan([move(kinds[0], a, FINE), move(kinds[1], b, FINE)], q_start)
    assert_at(traj, robot, b.pose)
    assert_within_limits(traj, robot)
    # acceleration continuous: its steps are bounded like those of the unblended motion
    steps = np.max(np.abs(np.diff(traj.qdd, axis=0)))
    assert steps <= 2.0 * np.max(np.abs(np.diff(stop.qdd, axis=0)))
    assert traj.duration < stop.duration                 # it did not stop at A
    speed = traj.tcp_speed
    moving = np.nonzero(speed > 1e-3)[0]
    assert np.all(speed[moving[0]:moving[-1]] > 1e-3)
    p = robot.fk(traj.q)[:, :3, 3]
    d = np.linalg.norm(p - a.pose[:3, 3], axis=1)
    assert d.min() > 1e-4                                # the corner is cut ...
    k = int(np.argmin(d))
    assert d[k] <= 0.03                                  # ... inside the zone
