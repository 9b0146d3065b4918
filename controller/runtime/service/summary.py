"""After a program run: how well the measured motion followed the plan (``controller run``).

The measured path is the drives' actual joint positions through forward kinematics, with the
tool the program had active at each instant (its TOOL: the same TCP the plan is of); its
deviation from the planned path is geometric (the distance of each measured TCP point to the
planned TCP polyline), so the drives' lag behind their setpoints does not count as deviation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree


def path_deviation(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Distance [m] of each point (M, 3) to the polyline ``path`` (N, 3).

    The nearest vertex is found with a k-d tree; the distance is then to the two segments
    around it (exact for a polyline sampled finer than its curvature radius).
    """
    points = np.asarray(points, dtype=float)
    path = np.asarray(path, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or path.ndim != 2 or path.shape[1] != 3:
        raise ValueError(f"points and path must be (M, 3) and (N, 3), got {points.shape} and {path.shape}")
    if len(points) == 0:
        return np.zeros(0)
    if len(path) == 1:
        return np.linalg.norm(points - path[0], axis=1)
    _, idx = cKDTree(path).query(points, k=4)
    best = np.full(len(points), np.inf)
    for k in range(idx.shape[1]):
        for i0 in (idx[:, k] - 1, idx[:, k]):
            i0 = np.clip(i0, 0, len(path) - 2)
            a, b = path[i0], path[i0 + 1]
            ab = b - a
            h = np.einsum("ij,ij->i", points - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-30)
            h = np.clip(h, 0.0, 1.0)
            d = np.linalg.norm(a + h[:, None] * ab - points, axis=1)
            best = np.minimum(best, d)
    return best


@dataclass
class RunSummary:
    """What ``controller run`` prints (SI inside; :meth:`lines` converts to mm and degrees)."""

    program: str
    result: str                       # done, fault, error, stopped, timeout
    cycle_time: float                 # s of controller time from run to the end
    wall_time: float                  # s
    cycles: int
    period: float
    loop_time: float                  # s, mean wall time per cycle
    max_following_error: np.ndarray   # (6,) rad
    max_deviation: float              # m
    end_error: float                  # m, measured end TCP vs the planned end
    alarms: list = field(default_factory=list)
    message: str | None = None

    @property
    def realtime_factor(self) -> float:
        return self.cycle_time / self.wall_time if self.wall_time > 0 else float("inf")

    def lines(self) -> list[str]:
        fe = " ".join(f"J{i + 1} {np.degrees(v):.4f}" for i, v in enumerate(self.max_following_error))
        out = [
            f"program          {self.program}: {self.result}",
            f"cycle time       {self.cycle_time:.3f} s ({self.cycles} cycles of {self.period * 1e3:g} ms; "
            f"{self.wall_time:.2f} s wall, {self.realtime_factor:.1f}x real time, "
            f"{self.loop_time * 1e3:.3f} ms per cycle)",
            f"following error  max per axis (deg): {fe}",
            f"path deviation   max planned vs measured (TCP of drive feedback, program's tool): {self.max_deviation * 1e3:.4f} mm",
            f"end point        {self.end_error * 1e3:.4f} mm from the planned last point",
        ]
        if self.alarms:
            out.append(f"alarms           {len(self.alarms)}:")
            out += [f"  {a['code']} axis {a['axis'] or '-'} t={a['time']:.3f} s [{a['severity']}] {a['text']}"
                    for a in self.alarms]
        else:
            out.append("alarms           none")
        if self.message:
            out.append(f"message          {self.message}")
        return out
