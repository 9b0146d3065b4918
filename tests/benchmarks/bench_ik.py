"""Benchmark: the SR4C's closed-form IK (numpy, batched) and numeric IK against py-opw-kinematics.

Prints one JSON object. Poses are the FK of seeded random joint vectors within the limits;
every figure is the best of several repeats, measured in this run on this machine:

- ``batch_all_branches``: ``robot.ik_branches`` on N poses, all eight branches (per pose);
- ``batch_with_turns_and_limits``: ``robot.ik_candidates`` (branches x turns of joints 4/6, limit mask);
- ``single_pose``: one ``ik_branches`` call, one ``ik_all`` call and one ``ik`` (nearest) call;
- ``numeric``: Pinocchio DLS warm-started 0.05 rad (1 sigma per joint) from the answer:
  iterations and time per solve;
- the peer, py-opw-kinematics (Rust), on the same poses: ``reach`` (all eight branches,
  one thread) and ``batch_inverse`` (one solution per pose), through its compiled core with
  flattened matrices (its fastest path), plus how well its solutions agree with ours.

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

# The SR4C in OPW parameters (Brandstoetter et al. 2014), found by matching FK to 1e-12:
# a1 = dh a1, a2 = -dh a3, c1 = d1, c2 = dh a2, c3 = d4, c4 = d6, and these offsets / flips.
OPW_OFFSETS = (0.0, 0.0, -np.pi / 2, 0.0, -np.pi / 2, np.pi / 2)
OPW_FLIPS = (False, True, True, False, True, False)



def opw_robot(robot):
    from py_opw_kinematics._internal import KinematicModel, Robot

    a, _, d, _ = robot.dh.T
    model = KinematicModel(a1=a[0], a2=-a[2], b=0.0, c1=d[0], c2=a[1], c3=d[3], c4=d[5],
                           offsets=OPW_OFFSETS, flip_axes=OPW_FLIPS)
    return Robot(model, degrees=False)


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

    peer = {"name": "py-opw-kinematics", "version": importlib.metadata.version("py-opw-kinematics")}
    ours_b = robot.ik_all(T)
    try:
        opw = opw_robot(robot)
        flat = np.ascontiguousarray(T.reshape(n, 16))
        opw.reach(flat[:10], None, None, 1)
        t_reach = best_time(lambda: opw.reach(flat, None, None, 1), args.repeats)
        t_binv = best_time(lambda: opw.batch_inverse(flat, None, None), args.repeats)
        t_opw_one = best_time(lambda: [opw.inverse(T[i], None, None) for i in range(singles)], 3) / singles
        joints = np.asarray(opw.reach(flat, None, None, 1)[0]).reshape(n, 8, 6)
        exists = ~np.isnan(joints).any(axis=2)
        diff = ours_b.q[:, None, :, :] - joints[:, :, None, :]
        diff = (diff + np.pi) % (2 * np.pi) - np.pi  # joint windows may differ by a turn
        gap = np.abs(np.nan_to_num(diff, nan=0.0)).max(axis=3).min(axis=2)
        peer.update({
            "reach_all_branches_us_per_pose": t_reach / n * 1e6,
            "batch_inverse_one_solution_us_per_pose": t_binv / n * 1e6,
            "single_pose_inverse_us": t_opw_one * 1e6,
            "branches_found": int(exists.sum()),
            "max_gap_to_our_branches_rad": float(gap[exists].max()),
        })
    except ImportError as exc:  # the bench extra is not installed
        peer["error"] = f"not installed: {exc}"
        t_reach = None

    ours_us = t_branches / n * 1e6
    report = {
        "benchmark": "ik",
        "robot": robot.name,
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
        "speedup_vs_peer_all_branches": (t_reach / t_branches) if t_reach else None,
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
