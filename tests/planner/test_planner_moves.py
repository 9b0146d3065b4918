"""Each move type: ends at its target, stays on its geometry, within every limit."""

from __future__ import annotations

import numpy as np
import pytest

from controller.motion.rotations import rotation_angle
from controller.planner import JointTarget, MoveC, MoveJ, MoveL, MoveS, T1_SPEED, Zone

from planner_helpers import assert_at, assert_within_limits, cart


def test_movj_ends_at_joint_target_all_axes_together(robot, planner, q_start):
    q1 = q_start + np.radians([40, -20, 30, -60, 25, 90])
    traj = planner.plan([MoveJ(target=JointTarget(q1), velocity=0.5)], q_start)
    assert np.max(np.abs(traj.q[-1] - q1)) <= 1e-9
    assert np.allclose(traj.q[0], q_start)
    # a straight line in joint space: every axis at the same fraction at every sample
    frac = (traj.q - q_start) / (q1 - q_start)
    assert np.max(np.abs(frac - frac[:, :1])) < 1e-9
    assert_within_limits(traj, robot)
    # the tightest axis (joint 6 turns 90 deg, the others less relative to their speed) is at
    # most at VJ of its speed
    vj = np.max(np.abs(traj.qd) / robot.limits.velocity)
    assert 0.3 < vj <= 0.5 + 1e-6


def test_movj_slower_with_lower_vj(robot, planner, q_start):
    q1 = q_start + np.radians([60, 0, 0, 0, 0, 0])
    fast = planner.plan([MoveJ(target=JointTarget(q1), velocity=1.0)], q_start)
    slow = planner.plan([MoveJ(target=JointTarget(q1), velocity=0.1)], q_start)
    assert slow.duration > 3 * fast.duration
    assert np.max(np.abs(slow.qd[:, 0])) <= 0.1 * robot.limits.velocity[0] * (1 + 1e-9)


def test_movj_to_cartesian_target(robot, planner, q_start):
    tgt = cart(robot, q_start, dx=50, dz=-30, drpy=(10, 0, 0))
    traj = planner.plan([MoveJ(target=tgt, velocity=0.3)], q_start)
    assert_at(traj, robot, tgt.pose)
    assert_within_limits(traj, robot)


def test_movl_on_its_line_and_synchronised_slerp(robot, planner, q_start):
    tgt = cart(robot, q_start, dx=60, dy=-80, dz=40, drpy=(20, -10, 15))
    traj = planner.plan([MoveL(target=tgt, speed=0.2)], q_start)
    assert_at(traj, robot, tgt.pose)
    T = robot.fk(traj.q)
    p0, p1 = robot.fk(q_start)[:3, 3], tgt.pose[:3, 3]
    u = (p1 - p0) / np.linalg.norm(p1 - p0)
    rel = T[:, :3, 3] - p0
    off_line = np.linalg.norm(rel - (rel @ u)[:, None] * u, axis=1)
    assert off_line.max() <= 1e-6
    # orientation angle grows in proportion to the distance travelled (one S-curve for both)
    frac_pos = (rel @ u) / np.linalg.norm(p1 - p0)
    ang = rotation_angle(np.broadcast_to(T[0, :3, :3], T[:, :3, :3].shape), T[:, :3, :3])
    assert np.max(np.abs(ang / ang[-1] - frac_pos)) < 1e-6
    assert_within_limits(traj, robot, tcp_cap=0.2)


def test_movl_pure_reorientation_timed_by_angle(robot, planner, q_start):
    tgt = cart(robot, q_start, drpy=(0, 0, 40))
    traj = planner.plan([MoveL(target=tgt, speed=0.2)], q_start)
    assert_at(traj, robot, tgt.pose)
    p = robot.fk(traj.q)[:, :3, 3]
    assert np.max(np.linalg.norm(p - p[0], axis=1)) <= 1e-6
    # timed by the angle: 40 deg at the orientation speed limit takes well over 0.1 s
    R = robot.fk(traj.q)[:, :3, :3]
    omega = rotation_angle(R[:-1], R[1:]) / planner.period
    assert omega.max() <= planner.orientation_speed * (1 + 1e-6)
    assert traj.duration >= np.radians(40) / planner.orientation_speed
    assert_within_limits(traj, robot)


def test_movc_on_its_circle_through_via(robot, planner, q_start):
    via = cart(robot, q_start, dy=50, dz=50)
    tgt = cart(robot, q_start, dy=100, drpy=(0, 15, 0))
    traj = planner.plan([MoveC(via=via, target=tgt, speed=0.15)], q_start)
    assert_at(traj, robot, tgt.pose)
    p = robot.fk(traj.q)[:, :3, 3]
    p0, pv, p1 = p[0], via.pose[:3, 3], tgt.pose[:3, 3]
    # the circle through the three points: centre (p0 + p1) / 2 + ..., here a semicircle
    centre = 0.5 * (p0 + p1)
    r = np.linalg.norm(p0 - centre)
    assert abs(np.linalg.norm(pv - centre) - r) < 1e-9          # (the test's own geometry)
    n = np.cross(pv - p0, p1 - p0)
    n /= np.linalg.norm(n)
    assert np.max(np.abs(np.linalg.norm(p - centre, axis=1) - r)) <= 1e-6
    assert np.max(np.abs((p - centre) @ n)) <= 1e-6
    assert np.min(np.linalg.norm(p - pv, axis=1)) <= 0.15 * planner.period
    assert_within_limits(traj, robot, tcp_cap=0.15)


def test_movs_through_its_points(robot, planner, q_start):
    pts = tuple(cart(robot, q_start, dy=40 * k, dz=25 * np.sin(k), drpy=(0, 5 * k, 0),
                     name=f"S{k}") for k in range(1, 6))
    traj = planner.plan([MoveS(points=pts, speed=0.1)], q_start)
    assert_at(traj, robot, pts[-1].pose)
    T = robot.fk(traj.q)
    for pt in pts[:-1]:
        k = int(np.argmin(np.linalg.norm(T[:, :3, 3] - pt.pose[:3, 3], axis=1)))
        assert np.linalg.norm(T[k, :3, 3] - pt.pose[:3, 3]) <= 0.1 * planner.period
        assert float(rotation_angle(T[k, :3, :3], pt.pose[:3, :3])) < 2e-3
    speed = traj.tcp_speed
    assert speed[len(speed) // 4: 3 * len(speed) // 4].min() > 0.05     # no stops at the points
    assert_within_limits(traj, robot, tcp_cap=0.1)


def test_movs_control_vertices_end_at_last(robot, planner, q_start):
    pts = tuple(cart(robot, q_start, dy=30 * k, dz=30 * (k % 2)) for k in range(1, 7))
    traj = planner.plan([MoveS(points=pts, speed=0.1, mode="control")], q_start)
    assert_at(traj, robot, pts[-1].pose)
    assert_within_limits(traj, robot, tcp_cap=0.1)


def test_t1_caps_tcp_speed(robot, planner, q_start):
    tgt = cart(robot, q_start, dx=-100, dy=200, dz=50)
    traj = planner.plan([MoveL(target=tgt, speed=1.0)], q_start, t1=True)
    assert_at(traj, robot, tgt.pose)
    assert_within_limits(traj, robot, tcp_cap=T1_SPEED)
    assert traj.tcp_speed.max() > 0.9 * T1_SPEED
    q1 = q_start + np.radians([60, -20, 20, 0, 0, 0])
    traj = planner.plan([MoveJ(target=JointTarget(q1), velocity=1.0)], q_start, t1=True)
    assert_within_limits(traj, robot, tcp_cap=T1_SPEED)


def test_override_scales_speed(robot, planner, q_start):
    tgt = cart(robot, q_start, dy=150)
    full = planner.plan([MoveL(target=tgt, speed=0.2)], q_start)
    half = planner.plan([MoveL(target=tgt, speed=0.2)], q_start, override=0.5)
    assert half.tcp_speed.max() <= 0.1 * (1 + 1e-9)
    assert half.duration > 1.6 * full.duration       # (the ramps do not double)


def test_curvature_lowers_speed(robot, planner, q_start):
    # a 5 mm radius arc at 1 m/s: v <= sqrt(a_max / kappa)
    via = cart(robot, q_start, dy=5, dz=5)
    tgt = cart(robot, q_start, dy=10)
    traj = planner.plan([MoveC(via=via, target=tgt, speed=1.0)], q_start)
    v_curv = np.sqrt(planner.tcp_acc * 0.005)
    assert traj.tcp_speed.max() <= v_curv * (1 + 1e-6)
    assert_within_limits(traj, robot)


def test_joint_limits_lower_speed_not_fault(robot, planner, q_start):
    # a fast line that the wrist joints cannot follow at 2 m/s: slowed, still within limits
    tgt = cart(robot, q_start, dx=40, dy=-60, drpy=(60, 30, -50))
    traj = planner.plan([MoveL(target=tgt, speed=2.0)], q_start)
    assert_at(traj, robot, tgt.pose)
    assert_within_limits(traj, robot)
    assert np.max(np.abs(traj.qd) / robot.limits.velocity) > 0.5     # limited by the joints


def test_period_one_ms(robot, q_start):
    from controller.planner import Planner
    pl = Planner(robot, period=0.001)
    tgt = cart(robot, q_start, dz=50)
    traj = pl.plan([MoveL(target=tgt, speed=0.1)], q_start)
    assert np.allclose(np.diff(traj.t), 0.001)
    assert_at(traj, robot, tgt.pose)
    with pytest.raises(ValueError, match="period"):
        Planner(robot, period=0.02)


def test_movj_respects_the_taught_configuration(robot, planner, q_start):
    from controller.planner import CartesianTarget
    from controller.experiment.lemniscate import taught_points
    T = taught_points()[0]
    fuf = planner.plan([MoveJ(target=CartesianTarget(T, "P1", config="FUF"))], q_start)
    buf = planner.plan([MoveJ(target=CartesianTarget(T, "P1", config="BUF"))], q_start)
    assert robot.branch_of(fuf.q[-1]) == 1 and robot.branch_of(buf.q[-1]) == 5
    for traj in (fuf, buf):
        assert_at(traj, robot, T)


def test_seeded_random_programs(robot, planner, q_start):
    """Random chains of moves (seeded): each either plans within every limit and ends at its
    target, or is refused with a PlanningError that names it; never anything else."""
    from controller.errors import PlanningError
    rng = np.random.default_rng(20261212)
    planned = 0
    for trial in range(12):
        reqs = []
        for k in range(3):
            kind = rng.choice(["J", "L", "C", "S"])
            d = rng.uniform(-80, 80, 3)
            tgt = cart(robot, q_start, *d, drpy=tuple(rng.uniform(-25, 25, 3)), name=f"R{trial}{k}")
            zone = Zone(rng.choice([0.0, 0.005, 0.02]))
            speed = float(rng.uniform(0.05, 0.5))
            if kind == "J":
                reqs.append(MoveJ(target=tgt, velocity=float(rng.uniform(0.1, 1.0)), zone=zone))
            elif kind == "L":
                reqs.append(MoveL(target=tgt, speed=speed, zone=zone))
            elif kind == "C":
                via = cart(robot, q_start, *(d * 0.5 + rng.uniform(-30, 30, 3)))
                reqs.append(MoveC(via=via, target=tgt, speed=speed, zone=zone))
            else:
                pts = tuple(cart(robot, q_start, *(d * f + rng.uniform(-10, 10, 3)))
                            for f in (0.3, 0.6)) + (tgt,)
                reqs.append(MoveS(points=pts, speed=speed, zone=zone))
        try:
            traj = planner.plan(reqs, q_start)
        except PlanningError as exc:
            assert exc.move and exc.reason in ("unreachable", "joint_limit", "singular", "invalid")
            continue
        planned += 1
        assert_within_limits(traj, robot)
        assert_at(traj, robot, (reqs[-1].points[-1] if isinstance(reqs[-1], MoveS)
                                else reqs[-1].target).pose)
    assert planned >= 10


@pytest.mark.parametrize("d_mm", [0.0, 0.002, 0.3])
def test_tiny_and_empty_moves(robot, planner, q_start, d_mm):
    tgt = cart(robot, q_start, dy=d_mm)
    for req in (MoveL(target=tgt, speed=0.1), MoveJ(target=tgt)):
        traj = planner.plan([req], q_start)
        assert_at(traj, robot, tgt.pose)
        assert_within_limits(traj, robot)
