"""Benchmark: the closed-form IK (numpy, batched) of every shipped arm against py-opw-kinematics.

Prints one JSON object. Poses are the FK of seeded random joint vectors within the limits;
every figure is the best of several repeats, measured in this run on this machine:

- ``arms``: per shipped arm, ``robot.ik_all`` on N poses, all eight branches (µs per pose), and
  for the OPW arms the peer's ``reach`` (all eight branches, one thread, its public API with the
  poses built beforehand) on the same poses, the speedup and the largest gap between the two
  (rad); the UR arm has no OPW peer (``peer: null``);

and in detail for the SR4C:

- ``batch_all_branches``: ``robot.ik_all`` on N poses, all eight branches (per pose);
- ``batch_with_turns_and_limits``: ``robot.ik_all(T).candidates`` (branches x turns of joints 4/6, limit mask);
- ``single_pose``: one ``ik_all`` call (branches), one ``ik_all(T).solutions()`` (within limits)
  and one ``ik_nearest`` call;
- ``numeric``: Pinocchio DLS warm-started 0.05 rad (1 sigma per joint) from the answer:
  iterations and time per solve;
- the peer, py-opw-kinematics (Rust), on the same poses: ``reach`` (all eight branches,
  one thread) and ``batch_inverse`` (one solution per pose), plus how well its solutions agree
  with ours.

Run: ``.venv/bin/python tests/benchmarks/bench_ik.py [--poses 10000]``.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
import time

import numpy as np
from timing import best_time  # this folder is on sys.path when a script runs

from controller.robot import load_robot
from controller.robot.ik_numeric import solve_dls

ARMS = ("sr4c", "kr6_r700", "irb120", "irb2400_10", "lrmate200id7l", "gp8", "tx2_60", "ur5e")


def opw_robot(robot):
    """py-opw-kinematics with the OPW parameters our model read off the arm (its joint map is
    ``t = sign q - offset``, ours ``t = sign q + offset``)."""
    import py_opw_kinematics as opw

    p = robot.closed_form.params
    model = opw.KinematicModel(a1=p.a1, a2=p.a2, b=p.b, c1=p.c1, c2=p.c2, c3=p.c3, c4=p.c4,
                               offsets=tuple(-o for o in p.offsets),
                               flip_axes=tuple(bool(s < 0) for s in p.signs))
    return opw.Robot(model, degrees=False)


def branch_gap(ours: np.ndarray, theirs: np.ndarray) -> float:
    """Largest distance [rad] from a peer branch (N, 8, 6; NaN where none) to our nearest."""
    exists = ~np.isnan(theirs).any(axis=2)
    diff = (ours[:, None, :, :] - theirs[:, :, None, :] + np.pi) % (2 * np.pi) - np.pi
    gap = np.abs(np.nan_to_num(diff, nan=0.0)).max(axis=3).min(axis=2)
    return float(gap[exists].max())


def per_arm(n: int, repeats: int) -> dict:
    """µs per pose, all branches, batched, for every arm; the peer beside each OPW arm."""
    from scipy.spatial.transform import RigidTransform

    out = {}
    for key in ARMS:
        robot = load_robot(key)
        q = np.random.default_rng(2026).uniform(robot.limits.lower, robot.limits.upper, size=(n, 6))
        T = robot.fk(q)
        robot.ik_all(T[:10])
        t_ours = best_time(lambda: robot.ik_all(T), repeats)
        row = {"ik": robot.ik_family, "ours_us_per_pose": t_ours / n * 1e6, "peer": None}
        if robot.ik_family == "opw":
            peer = opw_robot(robot)
            poses = RigidTransform.from_matrix(T)
            peer.reach(RigidTransform.from_matrix(T[:10]))
            t_peer = best_time(lambda: peer.reach(poses), repeats)
            row["peer"] = {"reach_us_per_pose": t_peer / n * 1e6,
                           "max_gap_rad": branch_gap(robot.ik_all(T).q, peer.reach(poses).joints)}
            row["speedup"] = t_peer / t_ours
        out[key] = row
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=10_000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    n = args.poses

    robot = load_robot("sr4c")
    rng = np.random.default_rng(2026)
    q_true = rng.uniform(robot.limits.lower, robot.limits.upper, size=(n, 6))
    T = robot.fk(q_true)

    robot.ik_all(T[:10])  # warm up
    t_branches = best_time(lambda: robot.ik_all(T), args.repeats)
    t_cands = best_time(lambda: robot.ik_all(T).candidates, max(3, args.repeats // 2))

    singles = 300
    t_one_branch = best_time(lambda: [robot.ik_all(T[i]) for i in range(singles)], 3) / singles
    t_one_all = best_time(lambda: [robot.ik_all(T[i]).solutions() for i in range(singles)], 3) / singles
    t_one_ik = best_time(lambda: [robot.ik_nearest(T[i], q_true[i] + 0.01) for i in range(singles)], 3) / singles

    m = 300
    starts = q_true[:m] + rng.normal(0.0, 0.05, size=(m, 6))
    arm = robot.pinocchio
    results = []
    t0 = time.perf_counter()
    for i in range(m):
        results.append(solve_dls(arm, T[i], starts[i]))
    t_numeric = (time.perf_counter() - t0) / m
    iters = np.array([r.iterations for r in results])

    from scipy.spatial.transform import RigidTransform

    peer = {"name": "py-opw-kinematics", "version": importlib.metadata.version("py-opw-kinematics")}
    ours_b = robot.ik_all(T)
    opw = opw_robot(robot)
    poses = RigidTransform.from_matrix(T)
    opw.reach(RigidTransform.from_matrix(T[:10]))
    t_reach = best_time(lambda: opw.reach(poses), args.repeats)
    t_binv = best_time(lambda: opw.batch_inverse(poses), args.repeats)
    t_opw_one = best_time(lambda: [opw.inverse(RigidTransform.from_matrix(T[i])) for i in range(singles)],
                          3) / singles
    joints = opw.reach(poses).joints
    peer.update({
        "reach_all_branches_us_per_pose": t_reach / n * 1e6,
        "batch_inverse_one_solution_us_per_pose": t_binv / n * 1e6,
        "single_pose_inverse_us": t_opw_one * 1e6,
        "branches_found": int((~np.isnan(joints).any(axis=2)).sum()),
        "max_gap_to_our_branches_rad": branch_gap(ours_b.q, joints),
    })
    arms = per_arm(n, args.repeats)

    ours_us = t_branches / n * 1e6
    report = {
        "benchmark": "ik",
        "robot": robot.name,   # the detailed figures below; every arm under "arms"
        "poses": n,
        "cpu_count": os.cpu_count(),
        "numpy": np.__version__,
        "ours": {
            "batch_all_branches_us_per_pose": ours_us,
            "batch_with_turns_and_limits_us_per_pose": t_cands / n * 1e6,
            "reachable_branches": int(ours_b.reachable.sum()),
            "single_pose_ik_branches_us": t_one_branch * 1e6,
            "single_pose_ik_all_us": t_one_all * 1e6,
            "single_pose_ik_nearest_us": t_one_ik * 1e6,
            "numeric_dls_warm_start": {
                "start_noise_rad": 0.05,
                "converged": int(sum(r.converged for r in results)),
                "solves": m,
                "iterations_median": float(np.median(iters)),
                "iterations_max": int(iters.max()),
                "us_per_solve": t_numeric * 1e6,
            },
        },
        "peer": peer,
        "target_us_per_pose": 3.0,
        "meets_target": ours_us <= 3.0,
        "speedup_vs_peer_all_branches": t_reach / t_branches,
        "arms": arms,
        "target_speedup_each_opw_arm": 5.0,
        "meets_speedup_target": all(a["speedup"] >= 5.0 for a in arms.values() if a["ik"] == "opw"),
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
