"""The sensitivity map of collision supervision: which forces at the TCP the residual can see.

Motion supervision compares each joint's measured torque with the model's and alarms where the
difference exceeds the joint's threshold ``th_i`` [N m]. A force ``f`` [N] at the TCP (world
axes) changes the joint torques by ``J_v(q)^T f`` (``J_v``: the linear rows of the TCP
Jacobian), so it is seen when ``max_i |J_v[:, i] . f| / th_i > 1``: along a unit direction
``u`` the smallest detectable force is

    F_min(u) = 1 / max_i (|J_v[:, i] . u| / th_i).

Every residual observer has its weak directions: a force along the line through the axes of
joints 2 and 3 loads neither of them, and the wrist's small thresholds only help with a lever
(a tool). The weakest direction is the one of the largest ``F_min``: the vertex of the polytope
``{u : |J_v[:, i] . u| <= 1 / th_i}`` farthest from the origin (three of its faces meet there),
found exactly among the intersections of every three faces. Where ``J_v`` loses rank (a
singular pose) the polytope is unbounded: a direction no joint feels, ``F_min = inf``.

The map ignores the arm's motion (a force during motion is seen the same way; the threshold's
dynamic part, raised while the model torque changes fast, is in the ``thresholds`` given).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

#: [%] the largest collision sensitivity setting (100 the default, lower more sensitive, 0 off).
MAX_SENSITIVITY = 500.0
#: [m] the largest retract after a collision stop (a back-off, not a motion of its own:
#: ``set_collision_retract``, ``SUPERVISION(...) RETRACT=``), and the one when none is given.
MAX_RETRACT = 0.050
DEFAULT_RETRACT = 0.005
#: The six world directions of the map, with their names.
DIRECTIONS = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0),
              "+z": (0, 0, 1), "-z": (0, 0, -1)}
_RANK_TOL = 1e-9


@dataclass(frozen=True)
class SensitivityMap:
    """The smallest detectable force at the TCP in one pose.

    Attributes
    ----------
    directions : dict of str -> float
        Per world direction (``"+x"`` ...), the smallest force [N] supervision sees along it
        (``inf``: none).
    weakest : ndarray (3,)
        The unit direction (world axes) of the largest smallest-detectable force.
    weakest_force : float
        [N] along it (``inf``: a blind direction, the pose is singular for the TCP).
    strongest_force : float
        [N] along the best direction (the smallest force seen at all).
    """

    directions: dict
    weakest: np.ndarray
    weakest_force: float
    strongest_force: float

    def visible(self, force: float) -> list[str]:
        """The world directions along which a force of ``force`` [N] is detected."""
        return [name for name, f in self.directions.items() if f < force]

    def as_dict(self) -> dict:
        """For the API (N, unit vector; None for an infinite force)."""
        finite = lambda f: None if not math.isfinite(f) else round(f, 1)  # noqa: E731
        return {"directions_n": {k: finite(v) for k, v in self.directions.items()},
                "weakest": [round(float(x), 4) for x in self.weakest],
                "weakest_n": finite(self.weakest_force), "strongest_n": finite(self.strongest_force)}


def sensitivities(values) -> tuple[float, ...]:
    """Six per-axis collision sensitivities [%] from one value (every axis) or six.

    Raises
    ------
    ValueError
        Not one or six finite numbers each 0 to :data:`MAX_SENSITIVITY`, naming the axis.
    """
    try:
        values = [float(v) for v in np.atleast_1d(np.asarray(values, dtype=float)).ravel()]
    except (TypeError, ValueError):
        raise ValueError(f"a collision sensitivity is a number in %, got {values!r}") from None
    if len(values) not in (1, 6):
        raise ValueError(f"give one collision sensitivity for every axis or six, got {len(values)}")
    if len(values) == 1:
        values = values * 6
    for axis, v in enumerate(values, 1):
        if not (math.isfinite(v) and 0.0 <= v <= MAX_SENSITIVITY):
            raise ValueError(f"axis {axis}'s collision sensitivity must be a finite number, 0 (off) to "
                             f"{MAX_SENSITIVITY:g} %, got {v!r}")
    return tuple(values)


def force_to_detect(jv: np.ndarray, thresholds: np.ndarray, direction) -> float:
    """``F_min(u)`` [N] along ``direction`` (3,) (normalised here) for TCP Jacobian linear rows
    ``jv`` (3, 6) and joint thresholds (6,) [N m] (0 or less: that joint does not supervise)."""
    u = np.asarray(direction, dtype=float)
    u = u / np.linalg.norm(u)
    a = _scaled(jv, thresholds)
    worst = float(np.max(np.abs(u @ a))) if a.size else 0.0
    return math.inf if worst <= 0.0 else 1.0 / worst


def _scaled(jv: np.ndarray, thresholds: np.ndarray) -> np.ndarray:
    """The columns ``J_v[:, i] / th_i`` (3, k) of the supervising joints."""
    th = np.asarray(thresholds, dtype=float)
    on = th > 0.0
    return np.asarray(jv, dtype=float)[:, on] / th[on]


def _weakest(a: np.ndarray) -> tuple[np.ndarray, float]:
    """The unit direction of the largest ``1 / max_i |a_i . u|`` and that value (see the module
    docstring); ``a`` (3, k)."""
    k = a.shape[1]
    if k < 3 or np.linalg.matrix_rank(a, tol=_RANK_TOL * max(1.0, np.abs(a).max())) < 3:
        _, _, vt = np.linalg.svd(a.T) if k else (None, None, np.eye(3))
        return vt[-1] / np.linalg.norm(vt[-1]), math.inf
    best, best_u = -1.0, None
    for idx in itertools.combinations(range(k), 3):
        rows = a[:, idx].T                     # (3, 3): three faces a_i . x = +-1
        if abs(np.linalg.det(rows)) < _RANK_TOL:
            continue
        inv = np.linalg.inv(rows)
        for signs in itertools.product((1.0, -1.0), repeat=3):
            x = inv @ np.array(signs)
            if np.max(np.abs(x @ a)) <= 1.0 + 1e-9:     # a vertex of the polytope
                r = float(np.linalg.norm(x))
                if r > best:
                    best, best_u = r, x / r
    return best_u, best


def sensitivity_map(robot, q, thresholds, tool=None) -> SensitivityMap:
    """The map at joints ``q`` (6,) [rad] for joint thresholds (6,) [N m], the TCP of ``tool``
    (4, 4) flange-to-TCP (default the robot file's).

    Raises
    ------
    ValueError
        ``q`` or ``thresholds`` not 6 finite numbers.
    """
    q = np.asarray(q, dtype=float)
    th = np.asarray(thresholds, dtype=float)
    if q.shape != (6,) or th.shape != (6,) or not (np.all(np.isfinite(q)) and np.all(np.isfinite(th))):
        raise ValueError(f"q and thresholds must be 6 finite numbers each, got shapes {q.shape}, {th.shape}")
    jv = robot.jacobian(q, tool)[:3]
    a = _scaled(jv, th)
    directions = {name: force_to_detect(jv, th, u) for name, u in DIRECTIONS.items()}
    weakest, weakest_force = _weakest(a)
    strongest = float(np.max(np.linalg.norm(a, axis=0))) if a.size else 0.0
    return SensitivityMap(directions=directions, weakest=np.asarray(weakest, dtype=float),
                          weakest_force=weakest_force,
                          strongest_force=math.inf if strongest <= 0 else 1.0 / strongest)
