"""Benchmark of the motion planner on the seed paper's lemniscate; prints ONE JSON object.

Ours: ``Planner.plan`` of the 316-vertex NURBS lemniscate at 100 mm/s from its start joints,
IK per sample included, at 1 ms and 4 ms: planning time per sample, as a multiple of real time
(trajectory duration / planning time), peak memory (tracemalloc).

Peers, measured in the same run:

- roboticstoolbox-python: ``ctraj`` (Cartesian SE3 interpolation between two poses, no IK) and
  ``mstraj`` (multi-segment via-point trajectory through the 316 vertices' 6-D poses), time per
  produced sample;
- TOPP-RA: the time-optimal parametrisation of the same joint path (our IK grid of the curve,
  cubic spline in joint space, plus the arc length as a 7th coordinate so the 100 mm/s TCP cap
  and the path acceleration limit apply) under the same joint velocity and acceleration limits.
  Reported: its duration, ours ÷ its, and the samples (1 ms) of each that exceed a limit
  (TOPP-RA has no jerk limit and checks its constraints only on its grid).

Run: ``.venv/bin/python tests/benchmarks/bench_planner.py`` (about half a minute).
"""

from __future__ import annotations

import json
import time
import tracemalloc

import numpy as np
from timing import HostShare, best_time_with_result  # this folder is on sys.path when a script runs

from controller.planner import CartesianTarget, MoveS, Planner
from controller.experiment.lemniscate import lemniscate_vertices
from controller.planner.trajectory import derivatives
from controller.robot import load_robot

SPEED = 0.1
REPEATS = 5


def _start_joints(robot, planner, verts):
    """The start configuration the planner's MOVJ look-ahead picks for the lemniscate."""
    from controller.planner import MoveJ
    reqs = [MoveJ(target=CartesianTarget(verts[0])),
            MoveS(points=tuple(CartesianTarget(T) for T in verts), speed=SPEED, mode="control")]
    return next(iter(planner.iter_plan(reqs, robot.home))).q[-1]


def _best_time(fn, repeats=REPEATS):
    return best_time_with_result(fn, repeats)


def _violations(qd, qdd, robot, tol=1e-6):
    lim = robot.limits
    return int(np.sum(np.any((np.abs(qd) > lim.velocity * (1 + tol))
                             | (np.abs(qdd) > lim.acceleration * (1 + tol)), axis=1)))


def bench_ours(robot, verts, q0):
    req = [MoveS(points=tuple(CartesianTarget(T) for T in verts), speed=SPEED, mode="control")]
    out = {}
    for period in (0.001, 0.004):
        planner = Planner(robot, period=period)
        planner.plan(req, q0)                                   # warm caches
        seconds, traj = _best_time(lambda: planner.plan(req, q0))
        tracemalloc.start()
        planner.plan(req, q0)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        out[f"{period * 1e3:g}ms"] = {
            "samples": len(traj),
            "trajectory_s": traj.duration,
            "planning_s": seconds,
            "per_sample_us": seconds / len(traj) * 1e6,
            "times_faster_than_real_time": traj.duration / seconds,
            "peak_memory_mb": peak / 1e6,
            "limit_violations": _violations(traj.qd, traj.qdd, robot),
            "tcp_speed_max_mm_s": float(traj.tcp_speed.max() * 1e3),
        }
    return out


def bench_rtb(verts):
    try:
        import roboticstoolbox as rtb
        from spatialmath import SE3
    except Exception as exc:  # noqa: BLE001 - reported, not hidden
        return {"error": f"{type(exc).__name__}: {exc}"}
    T0, T1 = SE3(verts[0], check=False), SE3(verts[158], check=False)
    n = 5000
    sec_c, _ = _best_time(lambda: rtb.ctraj(T0, T1, n), 3)
    from controller.motion.rotations import matrix_to_pose
    via = matrix_to_pose(verts)
    sec_m, traj = _best_time(lambda: rtb.mstraj(via, dt=0.001, tacc=0.05, qdmax=0.5), 3)
    m_samples = traj.q.shape[0]
    return {"ctraj_per_sample_us": sec_c / n * 1e6, "ctraj_samples": n,
            "mstraj_per_sample_us": sec_m / m_samples * 1e6, "mstraj_samples": m_samples,
            "note": "ctraj: SE3 interpolation only (no IK, no limits); mstraj: via points in "
                    "pose coordinates (no IK, no joint limits)"}


def bench_toppra(robot, planner, verts, q0, ours_duration):
    try:
        import toppra as ta
        import toppra.algorithm as algo
        import toppra.constraint as constraint
    except Exception as exc:  # noqa: BLE001
        return {"error": f"{type(exc).__name__}: {exc}"}
    ta.setup_logging("WARNING")
    moves = planner.paths.build_moves([MoveS(points=tuple(CartesianTarget(T) for T in verts),
                                             speed=SPEED, mode="control")], q0, robot.flange2tcp)
    path, _ = planner.paths.composite(moves)
    s = planner.paths.grid(path)
    (qg, sg), _ = planner._follow(path, s, q0, robot.flange2tcp, moves, refine=True)
    way = np.hstack([qg, sg[:, None]])                  # 7-D: joints + arc length
    t0 = time.perf_counter()
    tpath = ta.SplineInterpolator(sg, way)
    vlim = np.append(robot.limits.velocity, SPEED)
    alim = np.append(robot.limits.acceleration, planner.tcp_acc)
    cons = [constraint.JointVelocityConstraint(np.stack([-vlim, vlim], axis=1)),
            constraint.JointAccelerationConstraint(np.stack([-alim, alim], axis=1))]
    inst = algo.TOPPRA(cons, tpath, gridpoints=np.linspace(0, sg[-1], 1001),
                       parametrizer="ParametrizeConstAccel")
    jt = inst.compute_trajectory(0, 0)
    seconds = time.perf_counter() - t0
    if jt is None:
        return {"error": "TOPP-RA found no parametrisation"}
    dur = float(jt.duration)
    t = np.arange(0.0, dur, 0.001)
    q = jt(t)[:, :6]
    qd_fd, qdd_fd, _ = derivatives(q, 0.001)
    return {"duration_s": dur, "planning_s": seconds,
            "ours_over_toppra": ours_duration / dur,
            "limit_violations_1ms": _violations(qd_fd, qdd_fd, robot),
            "note": "same joint path, joint velocity/acceleration limits, TCP speed <= 100 mm/s "
                    "and path acceleration; no jerk limit (ours also limits jerk)"}


def main() -> None:
    host = HostShare()
    robot = load_robot("sr4c")
    planner = Planner(robot, period=0.001)
    verts = lemniscate_vertices()
    q0 = _start_joints(robot, planner, verts)
    ours = bench_ours(robot, verts, q0)
    result = {
        "benchmark": "planner: 316-vertex NURBS lemniscate at 100 mm/s on the SR4C, IK per sample",
        "ours": ours,
        "target_times_faster_than_real_time_at_1ms": 200,
        "peers": {
            "roboticstoolbox": bench_rtb(verts),
            "toppra": bench_toppra(robot, planner, verts, q0, ours["1ms"]["trajectory_s"]),
        },
    }
    result.update(host.figures())     # wall-clock figures: trust them on a quiet host only
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
