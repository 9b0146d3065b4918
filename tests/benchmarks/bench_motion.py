"""Benchmark: motion math (NURBS, arc length, S-curve, sampling) against geomdl and Ruckig.

Prints one JSON object; each figure sits beside its peer, measured in this run on this machine
(best of several repeats):

- ``nurbs_eval``: point + first and second derivatives per u on a random rational cubic,
  ours (numpy, N points at once) vs geomdl's ``Curve.derivatives`` (pure Python, per point);
  also the largest difference between the two.
- ``arc_length``: the fast table for the paper's 316-vertex lemniscate (build time, pieces),
  vs adaptive Simpson (the paper's Formulas 15-17) and geomdl's ``length_curve`` (chords of
  evaluated points), with their relative differences; the inverse map u(s) per query.
- ``scurve``: planning per profile (``plan_scurve``), batched (``plan_scurve_batch``) and
  Ruckig's Python ``calculate`` per call, on the same seeded rest-to-rest cases, and the
  largest relative duration difference; moving-boundary (v0, v1 != 0) batched as well.
- ``sampling``: cost per sample point of ``profile.sample``, of a batch, and of a whole path
  sample (S-curve s(t) → u(s) → NURBS point).
- ``arc_length.feed_fluctuation_at_100mm_s``: ``max |ΔC| / (v T) - 1`` at 1 ms and 4 ms, ours
  beside the common first-order Taylor update ``u += v T / |C'(u)|`` (the paper gives no u(s)).

Run: ``.venv/bin/python tests/benchmarks/bench_motion.py [--profiles 10000]``.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json

import numpy as np
from timing import best_time  # this folder is on sys.path when a script runs

from controller.motion.arclength import adaptive_simpson_length
from controller.motion.lemniscate import lemniscate_control_vertices
from controller.motion.nurbs import NurbsCurve
from controller.motion.scurve import plan_scurve, plan_scurve_batch
from controller.motion.scurve_math import change_distance



def bench_nurbs(rng, n_points: int, n_geomdl: int) -> dict:
    from geomdl import NURBS

    ctrl = rng.normal(size=(12, 3))
    weights = rng.uniform(0.3, 3.0, 12)
    curve = NurbsCurve(ctrl, degree=3, weights=weights)
    g = NURBS.Curve()
    g.degree = 3
    g.ctrlptsw = [list(p * w) + [w] for p, w in zip(ctrl, weights)]
    g.knotvector = list(curve.knots)
    u = rng.uniform(0, 1, n_points)
    ours = best_time(lambda: curve.derivatives(u, 2), 5) / n_points
    ug = u[:n_geomdl]
    theirs = best_time(lambda: [g.derivatives(float(x), order=2) for x in ug], 3) / n_geomdl
    d = curve.derivatives(ug, 2)
    diff = max(float(np.max(np.abs(np.array(g.derivatives(float(x), order=2)) - d[:, i])))
               for i, x in enumerate(ug))
    return {"points": n_points, "ours_us_per_point": ours * 1e6,
            "geomdl_us_per_point": theirs * 1e6, "speedup": theirs / ours,
            "max_abs_difference": diff}


def feed_fluctuation(points: np.ndarray, step: float) -> float:
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return float(np.max(np.abs(chords / step - 1.0)))


def taylor_pass(curve: NurbsCurve, step: float) -> np.ndarray:
    """The textbook first-order update u_{k+1} = u_k + Δs / |C'(u_k)| (one point at a time)."""
    u, out = 0.0, []
    while u < 1.0:
        out.append(u)
        u = u + step / float(np.linalg.norm(curve.evaluate(u, 1)))
    return curve.evaluate(np.array(out))


def bench_arc_length(n_queries: int) -> dict:
    from geomdl import BSpline, operations

    positions, _ = lemniscate_control_vertices()
    build = best_time(lambda: NurbsCurve.from_control_points(positions).arc_table, 7)
    curve = NurbsCurve.from_control_points(positions)
    table = curve.arc_table
    simpson_len = []
    simpson = best_time(lambda: simpson_len.append(adaptive_simpson_length(curve, 0, 1, 1e-12)), 3)
    g = BSpline.Curve()
    g.degree = 3
    g.ctrlpts = positions.tolist()
    g.knotvector = list(curve.knots)
    g.sample_size = 2000
    geomdl_len = []
    geomdl_t = best_time(lambda: geomdl_len.append(operations.length_curve(g)), 1)
    s = np.linspace(0, table.total, n_queries)
    inverse = best_time(lambda: curve.param_at_length(s), 5) / n_queries
    speed, feed = 0.100, {}
    for period in (0.001, 0.004):
        step = speed * period
        pts = curve.evaluate(curve.param_at_length(np.arange(0, table.total, step)))
        feed[f"{period * 1e3:.0f}ms"] = {"ours": feed_fluctuation(pts, step),
                                         "first_order_taylor": feed_fluctuation(taylor_pass(curve, step), step)}
    return {
        "vertices": positions.shape[0], "length_m": table.total,
        "table_build_ms": build * 1e3, "table_pieces": table.pieces,
        "simpson_tol_1e-12_ms": simpson * 1e3,
        "simpson_vs_table_rel": abs(simpson_len[0] - table.total) / table.total,
        "geomdl_length_curve_2000_samples_ms": geomdl_t * 1e3,
        "geomdl_vs_table_rel": abs(geomdl_len[0] - table.total) / table.total,
        "inverse_map_us_per_query": inverse * 1e6,
        "feed_fluctuation_at_100mm_s": feed,
    }


def _log_uniform(rng, lo, hi, n):
    return np.exp(rng.uniform(np.log(lo), np.log(hi), n))


def bench_scurve(rng, n: int) -> dict:
    import ruckig

    d = _log_uniform(rng, 1e-4, 10, n)
    v = _log_uniform(rng, 1e-2, 5, n)
    a = _log_uniform(rng, 1e-2, 50, n)
    j = _log_uniform(rng, 1e-1, 1e3, n)
    batch_t = best_time(lambda: plan_scurve_batch(d, v, a, j), 5)
    m = min(n, 2000)
    single_t = best_time(lambda: [plan_scurve(d[i], v[i], a[i], j[i]) for i in range(m)], 3)
    inp, otg, traj = ruckig.InputParameter(1), ruckig.Ruckig(1), ruckig.Trajectory(1)
    durations = np.empty(n)

    def run_ruckig():
        for i in range(n):
            inp.current_position = [0.0]
            inp.target_position = [float(d[i])]
            inp.max_velocity = [float(v[i])]
            inp.max_acceleration = [float(a[i])]
            inp.max_jerk = [float(j[i])]
            otg.calculate(inp, traj)
            durations[i] = traj.duration

    ruckig_t = best_time(run_ruckig, 3)
    batch = plan_scurve_batch(d, v, a, j)
    v0, v1 = v * rng.uniform(0, 1, n), v * rng.uniform(0, 1, n)
    need, _, _ = change_distance(np.maximum(v0, v1), v0, v1, a, j)
    dm = need * _log_uniform(rng, 1.0, 100.0, n)
    moving_t = best_time(lambda: plan_scurve_batch(dm, v, a, j, v0, v1), 5)
    return {
        "profiles": n,
        "plan_scurve_us_per_profile": single_t / m * 1e6,
        "batched_us_per_profile": batch_t / n * 1e6,
        "batched_moving_v0_v1_us_per_profile": moving_t / n * 1e6,
        "ruckig_python_us_per_call": ruckig_t / n * 1e6,
        "batched_vs_ruckig_rate": ruckig_t / batch_t,
        "max_rel_duration_diff_vs_ruckig": float(np.max(np.abs(batch.duration - durations) / durations)),
        "regime_counts": np.bincount(batch.regime_index, minlength=4).tolist(),
        "ruckig_version": importlib.metadata.version("ruckig"),
    }


def bench_sampling(rng) -> dict:
    p = plan_scurve(0.5, 0.25, 1.0, 10.0)
    t = np.linspace(0, p.duration, 100_000)
    single = best_time(lambda: p.sample(t), 5) / t.size
    batch = plan_scurve_batch(rng.uniform(0.1, 1, 100), 0.25, 1.0, 10.0)
    tb = np.linspace(0, batch.duration.max(), 1000)
    batched = best_time(lambda: batch.sample(tb), 5) / (100 * tb.size)
    positions, _ = lemniscate_control_vertices()
    curve = NurbsCurve.from_control_points(positions)
    prof = plan_scurve(curve.total_length, 0.1, 1.0, 10.0)
    tt = np.arange(0, prof.duration, 0.001)

    def path():
        s, _, _, _ = prof.sample(tt)
        return curve.evaluate(curve.param_at_length(np.clip(s, 0, curve.total_length)))

    path_t = best_time(path, 5) / tt.size
    return {"scurve_sample_ns_per_point": single * 1e9,
            "batch_sample_ns_per_point": batched * 1e9,
            "path_sample_us_per_point_scurve_u_of_s_nurbs": path_t * 1e6,
            "path_samples": int(tt.size)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profiles", type=int, default=10_000)
    parser.add_argument("--points", type=int, default=10_000)
    args = parser.parse_args()
    rng = np.random.default_rng(2026)
    result = {
        "benchmark": "motion",
        "peers": {"geomdl": importlib.metadata.version("geomdl"),
                  "ruckig": importlib.metadata.version("ruckig")},
        "nurbs_eval": bench_nurbs(rng, args.points, 300),
        "arc_length": bench_arc_length(100_000),
        "scurve": bench_scurve(rng, args.profiles),
        "sampling": bench_sampling(rng),
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
