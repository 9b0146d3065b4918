"""Time along a path: speed limits from curvature and joints, one chain of S-curves, sampling.

Erratum 2 of docs/robot.md: planning one rest-to-rest S-curve per interval stops at every point. Here
the whole continuous path gets one speed-limit profile ``v_lim(s)`` (programmed speed x override,
T1 cap, ``sqrt(a_max / kappa)``, joint velocity ``v_i / |dq_i/ds|``, joint acceleration
``sqrt(a_i / 2 / |d2q_i/ds2|)``, orientation speed), cut into pieces of nearly constant limit.
Boundary speeds between pieces come from a forward and a backward pass with the jerk-limited
reachable speed, so each piece is one S-curve from ``v0`` to ``v1`` (non-zero inside the path,
zero acceleration at its ends: acceleration is continuous across pieces and moves), planned by
the motion library's :func:`plan_scurve_batch`. The whole chain is then stretched uniformly to a
whole number of interpolation periods, so the last sample lands exactly on the end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controller.motion.scurve import plan_scurve_batch, reachable_speed


def pieces_from_limits(v_lim: np.ndarray, ratio: float = 1.08,
                       breaks: np.ndarray | None = None) -> np.ndarray:
    """Cut a grid's speed limits v_lim (n,) into pieces whose limit varies by at most ``ratio``.

    Returns the grid indices of the piece edges (K+1,), from 0 to n-1. ``breaks`` are grid
    indices that must be edges (where the programmed speed changes, or the path must stop).
    """
    n = v_lim.shape[0]
    forced = np.zeros(n, dtype=bool)
    if breaks is not None and len(breaks):
        forced[np.asarray(breaks, dtype=int)] = True
    forced, v_lim = forced.tolist(), v_lim.tolist()      # Python floats: the same values, faster
    edges = [0]
    lo = hi = v_lim[0]
    for i in range(1, n):
        v = v_lim[i]
        if forced[i - 1] and i - 1 != edges[-1]:
            edges.append(i - 1)
            lo, hi = min(v_lim[i - 1], v), max(v_lim[i - 1], v)
            continue
        lo2, hi2 = min(lo, v), max(hi, v)
        if hi2 > ratio * lo2 and i - 1 != edges[-1]:
            edges.append(i - 1)
            lo, hi = min(v_lim[i - 1], v), max(v_lim[i - 1], v)
        else:
            lo, hi = lo2, hi2
    if edges[-1] != n - 1:
        edges.append(n - 1)
    return np.asarray(edges, dtype=int)


@dataclass
class PathTiming:
    """The time law of one path: sampled arc length and its derivatives.

    ``t`` (N,) [s] from 0, ``s``, ``sd``, ``sdd``, ``sddd`` (N,) [m, m/s, m/s², m/s³];
    ``duration`` [s] (a whole number of periods); ``piece`` (N,) the piece of each sample;
    ``edges_s`` (K+1,) the pieces' arc-length edges, ``v_lim``, ``a_lim``, ``j_lim`` (K,).
    """

    t: np.ndarray
    s: np.ndarray
    sd: np.ndarray
    sdd: np.ndarray
    sddd: np.ndarray
    duration: float
    piece: np.ndarray
    edges_s: np.ndarray
    v_lim: np.ndarray
    a_lim: np.ndarray
    j_lim: np.ndarray
    v_bound: np.ndarray


def time_pieces(edges_s: np.ndarray, v_lim: np.ndarray, a_lim: np.ndarray, j_lim: np.ndarray,
                period: float, stop_edges: np.ndarray | None = None) -> PathTiming:
    """Chain one S-curve per piece (edges_s (K+1,) [m]; limits (K,)) and sample every period.

    The chain starts and ends at rest; ``stop_edges`` (indices into edges_s) stop there too.
    """
    d = np.diff(edges_s)
    k = d.shape[0]
    vb = np.empty(k + 1)
    vb[1:-1] = np.minimum(v_lim[:-1], v_lim[1:])
    vb[0] = vb[-1] = 0.0
    if stop_edges is not None and len(stop_edges):
        vb[np.asarray(stop_edges, dtype=int)] = 0.0
    for i in range(k):                                   # forward: what can be reached
        vb[i + 1] = min(vb[i + 1], float(reachable_speed(vb[i], d[i], a_lim[i], j_lim[i],
                                                         vb[i + 1])))
    for i in range(k - 1, -1, -1):                       # backward: what can still be braked
        vb[i] = min(vb[i], float(reachable_speed(vb[i + 1], d[i], a_lim[i], j_lim[i], vb[i])))
    batch = plan_scurve_batch(d, v_lim, a_lim, j_lim, vb[:-1], vb[1:])
    durations = batch.duration
    t_edges = np.concatenate([[0.0], np.cumsum(durations)])
    total = float(t_edges[-1])
    steps = max(1, int(math.ceil(total / period - 1e-9)))
    duration = steps * period
    c = total / duration                                 # <= 1: uniform slow-down to the grid
    t = np.arange(steps + 1) * period
    tau = np.minimum(t * c, total)
    piece = np.clip(np.searchsorted(t_edges, tau, side="right") - 1, 0, k - 1)
    s, v, a, j = batch.sample_rows(piece, tau - t_edges[piece])   # each sample in its piece
    s = s + edges_s[piece]
    s[-1] = edges_s[-1]
    s = np.minimum(s, edges_s[-1])
    return PathTiming(t=t, s=s, sd=v * c, sdd=a * c * c, sddd=j * c ** 3, duration=duration,
                      piece=piece, edges_s=edges_s, v_lim=v_lim, a_lim=a_lim, j_lim=j_lim,
                      v_bound=vb)
