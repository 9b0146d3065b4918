"""From branch solutions to what a caller asks for: turns, limits, the nearest solution, and why not.

The closed form (:mod:`controller.robot.kinematics_closed`) returns eight branches per pose with
each joint in one 2 pi window. Joints whose range spans more than a turn (SR4C: joints 4 and 6)
reach the same pose with ``q + 2 pi k`` too; this module enumerates those, filters by limits,
picks the nearest (the paper's Formula 62, weighted) and explains an empty answer.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from controller.errors import IKError
from controller.robot.kinematics_closed import BRANCH_LABELS, N_BRANCHES, BranchSolutions


@dataclass(frozen=True)
class TurnTable:
    """Whole-turn shifts that can bring a windowed joint value inside its limits.

    ``shifts`` (M, 6) [rad] lists every combination of ``2 pi k`` over the turn joints (zeros
    elsewhere); ``M = 1`` for an arm whose joints all span at most one turn.
    """

    shifts: np.ndarray
    turn_joints: tuple[int, ...]

    @classmethod
    def for_limits(cls, lower: np.ndarray, upper: np.ndarray, centers: np.ndarray) -> "TurnTable":
        two_pi = 2 * math.pi
        turn_joints = tuple(int(j) for j in np.flatnonzero(upper - lower > two_pi + 1e-9))
        options = []
        for j in turn_joints:
            k_lo = math.ceil((lower[j] - (centers[j] + math.pi)) / two_pi - 1e-12)
            k_hi = math.floor((upper[j] - (centers[j] - math.pi)) / two_pi + 1e-12)
            options.append([k * two_pi for k in range(k_lo, k_hi + 1)])
        rows = []
        for combo in itertools.product(*options):
            row = np.zeros(6)
            for j, value in zip(turn_joints, combo):
                row[j] = value
            rows.append(row)
        return cls(shifts=np.array(rows).reshape(-1, 6), turn_joints=turn_joints)


@dataclass(frozen=True)
class IKCandidates:
    """Every solution of N poses, with turns enumerated: fixed-size arrays with a mask.

    Attributes
    ----------
    q : ndarray, shape (N, M, 6)
        ``M = 8 * len(turns)`` candidates per pose [rad]; candidate ``m`` is branch
        ``branch[m]`` shifted by ``turns.shifts[m % len(turns)]``.
    valid : ndarray of bool, shape (N, M)
        Reachable and within every joint limit.
    reachable : ndarray of bool, shape (N, M)
    branch : ndarray of int, shape (M,)
        Branch index (0..7) of each candidate.
    singular : ndarray of bool, shape (N, M)
        Near a wrist, elbow or shoulder singularity.
    """

    q: np.ndarray
    valid: np.ndarray
    reachable: np.ndarray
    branch: np.ndarray
    singular: np.ndarray

    def solutions(self, i: int = 0) -> np.ndarray:
        """The valid solutions of pose ``i``, (K, 6), duplicates (within 1e-9 rad) removed."""
        q = self.q[i][self.valid[i]]
        same = np.abs(q[:, None, :] - q[None, :, :]).max(axis=2) <= 1e-9
        earlier = np.tril(same, k=-1).any(axis=1)  # equals a row listed before it
        return q[~earlier]


def expand_turns(branches: BranchSolutions, turns: TurnTable, lower: np.ndarray,
                 upper: np.ndarray, tol: float = 1e-9) -> IKCandidates:
    """All turn variants of every branch, (N, 8, 6) → (N, 8 M, 6), with validity masks."""
    n = branches.q.shape[0]
    m = turns.shifts.shape[0]
    q = (branches.q[:, :, None, :] + turns.shifts[None, None]).reshape(n, N_BRANCHES * m, 6)
    within = np.all((q >= lower - tol) & (q <= upper + tol), axis=-1)
    reachable = np.repeat(branches.reachable, m, axis=1)
    return IKCandidates(
        q=q,
        valid=within & reachable,
        reachable=reachable,
        branch=np.repeat(np.arange(N_BRANCHES), m),
        singular=np.repeat(branches.singular, m, axis=1),
    )


def nearest_turns_within(branches: BranchSolutions, turns: TurnTable, lower: np.ndarray,
                         upper: np.ndarray, q_near: np.ndarray, tol: float = 1e-9) -> IKCandidates:
    """Per branch, the one turn variant nearest ``q_near`` within the limits, (N, 8, 6) → (N, 8, 6).

    The (weighted) distance is a sum over joints, so each turn joint's shift is chosen alone:
    the whole turn ``k`` nearest ``q_near`` clipped to the turns that keep it inside its limits
    (an interval of ``k``). The same answer as searching :func:`expand_turns`' candidates, at
    8 candidates per pose instead of ``8 x 3^turn_joints`` (729 turn variants on a UR arm).
    """
    q = np.array(branches.q, dtype=float)
    two_pi = 2 * np.pi
    if turns.turn_joints:
        j = list(turns.turn_joints)
        qj = q[..., j]
        k_lo = np.ceil((lower[j] - tol - qj) / two_pi)
        k_hi = np.maximum(k_lo, np.floor((upper[j] + tol - qj) / two_pi))
        k = np.minimum(np.maximum(np.round((q_near[j] - qj) / two_pi), k_lo), k_hi)
        q[..., j] = qj + two_pi * k
    within = np.all((q >= lower - tol) & (q <= upper + tol), axis=-1)
    return IKCandidates(q=q, valid=within & branches.reachable, reachable=branches.reachable,
                        branch=np.arange(N_BRANCHES), singular=branches.singular)


def weighted_distance(q: np.ndarray, q_near: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Formula 62 with weights: ``sqrt(sum_i w_i (q_i - q_near_i)^2)``, (..., 6) → (...)."""
    return np.sqrt(np.sum(weights * (q - q_near) ** 2, axis=-1))


def check_weights(weights: np.ndarray | None) -> np.ndarray:
    """Per-joint weights (6,), all >= 0 and not all 0 (ones by default)."""
    if weights is None:
        return np.ones(6)
    w = np.asarray(weights, dtype=float)
    if w.shape != (6,) or not np.all(np.isfinite(w)) or np.any(w < 0) or not np.any(w > 0):
        raise ValueError(f"weights must be 6 finite numbers >= 0, not all 0; got {weights!r}")
    return w


def nearest(cands: IKCandidates, q_near: np.ndarray, weights: np.ndarray,
            allow: np.ndarray | None = None) -> int | None:
    """Index ``m`` of the allowed valid candidate of pose 0 nearest ``q_near``, or None."""
    ok = cands.valid[0] if allow is None else cands.valid[0] & allow
    if not ok.any():
        return None
    dist = np.where(ok, weighted_distance(cands.q[0], q_near, weights), np.inf)
    return int(np.argmin(dist))


def explain_no_solution(cands: IKCandidates, lower: np.ndarray, upper: np.ndarray,
                        joint_names: tuple[str, ...], pose_text: str,
                        reach_text: str) -> IKError:
    """The :class:`IKError` for pose 0 when no candidate is valid: out of reach or which limit."""
    if not cands.reachable[0].any():
        return IKError(f"pose {pose_text} is out of reach: {reach_text}; move the target closer "
                       "to the robot", reason="unreachable")
    q = cands.q[0]
    below = np.maximum(lower - q, 0.0)
    above = np.maximum(q - upper, 0.0)
    excess = np.where(cands.reachable[0][:, None], below + above, np.inf)
    m = int(np.argmin(excess.sum(axis=1)))
    j = int(np.argmax(excess[m]))
    need = math.degrees(q[m, j])
    lim = f"[{math.degrees(lower[j]):g}, {math.degrees(upper[j]):g}] deg"
    n_sol = len({int(b) for b in cands.branch[cands.reachable[0]]})
    return IKError(
        f"pose {pose_text} is reachable but every one of its {n_sol} solutions breaks a joint "
        f"limit: the closest ({BRANCH_LABELS[cands.branch[m]]}) needs {joint_names[j]} = "
        f"{need:.2f} deg, outside its limits {lim}; change the orientation or the position",
        reason="joint_limit", joint=j + 1)


@dataclass(frozen=True)
class IKSolutions(BranchSolutions):
    """Every branch of N poses (the :class:`BranchSolutions` fields), and on demand every turn
    of the joints spanning more than a turn within the limits (:attr:`candidates`).

    ``q`` is (N, 8, 6), the flags (N, 8); (8, 6) and (8,) for one (4, 4) pose.
    """

    turns: TurnTable
    lower: np.ndarray
    upper: np.ndarray

    @cached_property
    def candidates(self) -> IKCandidates:
        """Branches x turns with the limit mask, (N, M, 6) (N = 1 for one pose)."""
        fields = [np.asarray(getattr(self, name)) for name in
                  ("q", "reachable", "singular_wrist", "singular_elbow", "singular_shoulder")]
        if fields[0].ndim == 2:
            fields = [f[None] for f in fields]
        return expand_turns(BranchSolutions(*fields), self.turns, self.lower, self.upper)

    def solutions(self, i: int = 0) -> np.ndarray:
        """The solutions of pose ``i`` within the limits, (K, 6) [rad], duplicates removed,
        ordered by branch index then turn; K may be 0."""
        return self.candidates.solutions(i)
