"""Inverse kinematics along a path: one closed-form solution per sample, on one continuous branch.

The robot's closed form gives eight branch solutions per pose (:meth:`RobotModel.ik_all`).
Along a path a joint motion is continuous when each sample takes the solution nearest the
previous sample's; away from singularities that is one fixed branch index, and *through* a
singularity (the SR4C's wrist at q5 = 90 deg) it continues in the partner branch that meets it
there (erratum 5: keep the branch, never jump). :func:`track` builds these continuous tracks for
all eight start branches at once, unwraps every joint by continuity (joints 4 and 6 may turn
more than once) and reports, per track, the first sample that is out of reach, beyond a joint
limit, or where the motion jumps (a singularity that cannot be passed at non-zero speed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller.motion.rows import row_max, row_sum
from controller.robot import RobotModel
from controller.robot.kinematics_closed import N_BRANCHES

TWO_PI = 2.0 * np.pi
_SAME_BRANCH_STEP = 0.3   # [rad] summed over joints: above it, check whether another branch is nearer


def wrap_pi(x: np.ndarray) -> np.ndarray:
    """Angles wrapped into [-pi, pi] (either end at exactly +-pi)."""
    return x - TWO_PI * np.round(x * (1.0 / TWO_PI))


@dataclass
class Tracks:
    """Continuous joint tracks for N path samples, one per start branch.

    Attributes
    ----------
    q : ndarray, shape (N, 8, 6)
        Joints [rad] of each track (track ``b`` starts in branch ``b``), unwrapped by continuity
        from the start branch's solution (not yet shifted by whole turns to a start position).
    branch : ndarray of int, shape (N, 8)
        The branch each track is in at each sample.
    reachable : ndarray of bool, shape (N, 8)
    step : ndarray, shape (N, 8, 6)
        |q[k] - q[k-1]| [rad] (row 0 zero).
    """

    q: np.ndarray
    branch: np.ndarray
    reachable: np.ndarray
    step: np.ndarray

    def shifted_to(self, b: int, q_start: np.ndarray) -> np.ndarray:
        """Track ``b`` (N, 6), each joint shifted by whole turns to start nearest q_start."""
        return start_near(self.q[:, b], q_start)


def start_near(q: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """A joint track ``q`` (N, 6) [rad], each joint shifted by whole turns so that its first
    sample lies nearest ``q_start`` (6,) (the track's shape is unchanged; limits not checked)."""
    return q + TWO_PI * np.round((np.asarray(q_start) - q[0]) / TWO_PI)


def track(robot: RobotModel, poses: np.ndarray, tool: np.ndarray | None = None,
          q_ref: np.ndarray | None = None) -> Tracks:
    """Follow N poses (ordered along a path) continuously from each of the eight branches.

    Parameters
    ----------
    robot : RobotModel
    poses : ndarray, shape (N, 4, 4)
        ``world2tcp`` samples [m], close enough that no joint turns by pi between two.
    tool : ndarray, shape (4, 4), optional
    q_ref : ndarray, shape (6,), optional
        Used only at an exactly singular sample (see :meth:`RobotModel.ik_all`).

    Returns
    -------
    Tracks
    """
    sol = robot.ik_all(poses, tool, q_ref=q_ref)
    q, reach = sol.q, sol.reachable
    n = q.shape[0]
    branch = np.empty((n, N_BRANCHES), dtype=int)
    branch[0] = np.arange(N_BRANCHES)
    if n > 1:
        # Same-branch steps first; only where one is large (a branch meets another near a
        # singularity) compare with every branch: nearest[k, b] = branch at k+1 nearest b at k.
        same = row_sum(np.abs(wrap_pi(q[1:] - q[:-1])))                 # (N-1, 8)
        check = np.nonzero(row_max(same) > _SAME_BRANCH_STEP)[0]
        cur = np.arange(N_BRANCHES)
        last = 0
        for k in check:
            diff = np.abs(wrap_pi(q[k + 1][:, None, :] - q[k][None, :, :])).sum(axis=-1)
            nxt = np.argmin(diff, axis=0)                              # (8,) for each b at k
            if np.array_equal(nxt, np.arange(N_BRANCHES)):
                continue
            branch[last + 1:k + 1] = cur
            cur = nxt[cur]
            last = k
            branch[k + 1] = cur
        branch[last + 1:] = cur
    rows = np.arange(n)[:, None]
    qt = q[rows, branch]                                       # (N, 8, 6)
    rt = reach[rows, branch]
    steps = np.zeros_like(qt)
    if n > 1:
        d = wrap_pi(np.diff(qt, axis=0))
        steps[1:] = np.abs(d)
        qt = np.concatenate([qt[:1], qt[:1] + np.cumsum(d, axis=0)], axis=0)
    return Tracks(q=qt, branch=branch, reachable=rt, step=steps)


@dataclass(frozen=True)
class Problem:
    """Why a track fails: the first bad sample ``index``, ``reason`` and the 1-based ``joint``."""

    index: int
    reason: str
    joint: int | None = None
    value: float | None = None


def first_problem(q: np.ndarray, reachable: np.ndarray, step: np.ndarray, lower: np.ndarray,
                  upper: np.ndarray, max_step: np.ndarray | float,
                  tol: float = 1e-9) -> Problem | None:
    """The first sample of one track (q (N, 6)) that is unreachable, beyond limits or a jump.

    ``max_step`` (N,) or scalar [rad]: the largest joint change between two samples that still
    counts as continuous there.
    """
    bad_reach = ~reachable
    below = q < lower - tol
    above = q > upper + tol
    jump = step > np.asarray(max_step).reshape(-1, 1) if np.ndim(max_step) else step > max_step
    first = {}
    if bad_reach.any():
        first["unreachable"] = int(np.argmax(bad_reach))
    lim = below | above
    if lim.any():
        first["joint_limit"] = int(np.argmax(lim.any(axis=1)))
    if jump.any():
        first["singular"] = int(np.argmax(jump.any(axis=1)))
    if not first:
        return None
    reason = min(first, key=lambda r: (first[r], ("unreachable", "singular", "joint_limit").index(r)))
    k = first[reason]
    joint = None
    value = None
    if reason == "joint_limit":
        excess = np.maximum(lower - q[k], 0) + np.maximum(q[k] - upper, 0)
        joint = int(np.argmax(excess)) + 1
        value = float(q[k, joint - 1])
    elif reason == "singular":
        joint = int(np.argmax(step[k])) + 1
        value = float(step[k, joint - 1])
    return Problem(index=k, reason=reason, joint=joint, value=value)


def track_one(robot: RobotModel, poses: np.ndarray, start_branch: int,
              tool: np.ndarray | None = None, q_ref: np.ndarray | None = None):
    """One continuous track from ``start_branch`` (the fast form of :func:`track` for sampling).

    Returns ``(q, reachable, branch)``: joints (N, 6) [rad] unwrapped by continuity from the
    start branch's solution, reachability (N,) and the branch at each sample (N,). ``q_ref``
    (6,), as for :func:`track`.

    Only the start branch is solved, and every branch only at the samples after a large step
    (where the track may pass into a partner branch); from the first sample where it does, every
    branch of the rest: the same track as following all eight throughout.
    """
    start = int(start_branch)
    one = robot.ik_all(poses, tool, q_ref=q_ref, branch=start)
    q, reach = one.q[:, 0], one.reachable[:, 0]
    n = q.shape[0]
    branch = np.full(n, start, dtype=int)
    d = wrap_pi(np.diff(q, axis=0))
    big = np.nonzero(row_sum(np.abs(d)) > _SAME_BRANCH_STEP)[0]   # steps k -> k+1 that are large
    if big.size:
        after = robot.ik_all(poses[big + 1], tool, q_ref=q_ref).q              # (K, 8, 6)
        nearest = np.argmin(np.abs(wrap_pi(after - q[big][:, None])).sum(axis=-1), axis=1)
        moved = np.nonzero(nearest != start)[0]
        if moved.size:                        # into branch nearest[i] at sample k + 1
            k = int(big[moved[0]])
            rest = robot.ik_all(poses[k + 1:], tool, q_ref=q_ref)
            qr, rr, br = _follow_branches(rest.q, rest.reachable, int(nearest[moved[0]]))
            q, reach = np.concatenate([q[:k + 1], qr]), np.concatenate([reach[:k + 1], rr])
            branch[k + 1:] = br
            d = wrap_pi(np.diff(q, axis=0))
    if n > 1:
        q = np.concatenate([q[:1], q[:1] + np.cumsum(d, axis=0)], axis=0)
    return q, reach, branch


def _follow_branches(q: np.ndarray, reach: np.ndarray, start: int):
    """The track from branch ``start`` through every branch's solutions q (N, 8, 6): at each
    large step, the branch nearest the last sample. Returns its q (N, 6) (wrapped, not yet
    unwrapped), reachability (N,) and branch (N,)."""
    n = q.shape[0]
    branch = np.full(n, start, dtype=int)
    k0, cur = 0, start
    while k0 < n - 1:
        same = row_sum(np.abs(wrap_pi(q[k0 + 1:, cur] - q[k0:-1, cur])))
        big = np.nonzero(same > _SAME_BRANCH_STEP)[0]
        if big.size == 0:
            break
        k = k0 + int(big[0])                                   # step k -> k+1 is large
        diff = np.abs(wrap_pi(q[k + 1] - q[k, cur])).sum(axis=-1)
        nxt = int(np.argmin(diff))
        if nxt != cur:
            branch[k + 1:] = nxt
            cur = nxt
        k0 = k + 1
    rows = np.arange(n)
    return q[rows, branch], reach[rows, branch], branch
