"""What the closed forms share: the branch convention, their answer type and small helpers.

Two closed forms cover most industrial six-axis arms: the ortho-parallel arms with a spherical
wrist (:mod:`controller.robot.opw`: KUKA, ABB, FANUC, Yaskawa, Staubli and the SR4C) and the
arms with three parallel axes and an offset wrist (:mod:`controller.robot.ur`: Universal
Robots). :func:`controller.robot.model.closed_form_for` picks the one a robot file's DH rows
belong to, or says why neither applies; such arms use the numeric IK (:mod:`controller.robot.ik_numeric`) instead.

Branches
--------
Each pose has up to eight solutions, indexed ``b = 4 * shoulder + 2 * elbow + wrist``:

- ``shoulder`` 0 = front (joint 1 faces the wrist centre), 1 = back (joint 1 turned by pi);
- ``elbow`` 0 = up (the elbow lies above the shoulder-to-wrist line wherever that line points
  away from joint 1's axis, i.e. always at the back and in front unless the wrist centre is
  within ``a1`` of the axis; the label follows the sign of the elbow's interior angle so that
  it stays continuous there), 1 = down;
- ``wrist`` 0 = no flip (``sin(theta5) >= 0``, ``theta5 = q5 + offset5`` the DH angle), 1 = flip
  (``theta5 -> -theta5``, ``theta4 -> theta4 + pi``, ``theta6 -> theta6 + pi``).

Along a smooth Cartesian path that stays away from singularities, the solution of a fixed
branch ``b`` is a smooth joint path up to 2 pi wraps where a joint crosses its window's edge:
joints 4 and 6 (unwrap them with :func:`nearest_turns`) and, for the SR4C, joint 1 at +-180 deg,
which is also its limit. The solvers' ``branch_of`` names the branch of joint values. At a
singularity two branches meet
(wrist: ``w = 0`` and ``w = 1``; elbow: ``e = 0`` and ``e = 1``; shoulder: ``s = 0`` and ``s = 1``)
and a continuous joint motion *through* it continues in the other branch of that pair.

Singularities give finite answers, never NaN:

- wrist (``sin theta5 ~ 0``, joint axes 4 and 6 aligned; for the SR4C at ``q5 = 90 deg`` because
  of its -90 deg offset): joint 4 keeps the reference ``q_ref[3]`` once ``|sin theta5|`` falls
  below :data:`EXACT_EPS`, and joint 6 takes the rest of the rotation, so FK still matches;
- shoulder (wrist centre on joint 1's axis): joint 1 keeps ``q_ref[0]``;
- elbow (arm stretched or folded): the elbow cosine is clipped to [-1, 1]; poses beyond reach
  get the clipped (nearest-reach) answer with ``reachable = False``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from controller.errors import KinematicsError
from controller.robot.dh import dh_frames

N_BRANCHES = 8
#: Below this |sin theta5| (or wrist-centre distance from axis 1, in m) the angle is numerically
#: undefined and the reference value is used instead.
EXACT_EPS = 1e-10
#: Default thresholds for the singularity flags: |sin theta5|, |sin| of the elbow's interior
#: angle, and the wrist centre's distance from joint 1's axis [m].
WRIST_TOL = 1e-3
ELBOW_TOL = 1e-3
SHOULDER_TOL = 1e-3
#: Poses whose elbow cosine exceeds 1 by at most this are still reachable (rounding).
REACH_TOL = 1e-10

_DH_KEYS = {"a": 0, "alpha": 1, "d": 2}


def branch_parts(b: int) -> tuple[int, int, int]:
    """``(shoulder, elbow, wrist)`` of branch index ``b`` (0..7), each 0 or 1."""
    if not 0 <= int(b) < N_BRANCHES:
        raise ValueError(f"branch index must be 0..7, got {b}")
    return (int(b) >> 2) & 1, (int(b) >> 1) & 1, int(b) & 1


def branch_label(b: int) -> str:
    """Readable name of branch ``b``, e.g. ``"front up noflip"``."""
    s, e, w = branch_parts(b)
    return f"{('front', 'back')[s]} {('up', 'down')[e]} {('noflip', 'flip')[w]}"


BRANCH_LABELS: tuple[str, ...] = tuple(branch_label(b) for b in range(N_BRANCHES))


@dataclass(frozen=True)
class BranchSolutions:
    """Every branch's solution for N poses; see the module docstring for the branch index.

    Attributes
    ----------
    q : ndarray, shape (N, 8, 6) (or (8, 6) for one pose)
        Joint values [rad], each joint wrapped into its window ``[c - pi, c + pi)`` around the
        middle ``c`` of its limits; not limit-filtered and not unwrapped toward any reference.
    reachable : ndarray of bool, shape (N, 8) (or (8,))
        False where the pose is beyond the arm's reach for that branch (``q`` is then the clipped,
        nearest-reach answer: finite but with FK away from the pose).
    singular_wrist, singular_elbow, singular_shoulder : ndarray of bool, shape (N, 8) (or (8,))
        The branch is within the flag tolerance of that singularity.
    """

    q: np.ndarray
    reachable: np.ndarray
    singular_wrist: np.ndarray
    singular_elbow: np.ndarray
    singular_shoulder: np.ndarray

    @property
    def singular(self) -> np.ndarray:
        """Any of the three singularity flags, shape (N, 8)."""
        return self.singular_wrist | self.singular_elbow | self.singular_shoulder

    def column(self, b: int) -> "BranchSolutions":
        """Branch ``b`` (0..7) alone: ``q`` (N, 1, 6), flags (N, 1) (or (1, 6), (1,))."""
        branch_parts(b)                                  # 0..7, or a ValueError saying so
        return BranchSolutions(self.q[..., [b], :], *(getattr(self, name)[..., [b]] for name in (
            "reachable", "singular_wrist", "singular_elbow", "singular_shoulder")))


def ref_array(q_ref: np.ndarray | None, n: int) -> np.ndarray:
    """Reference joints broadcast to (N, 8, 6)."""
    if q_ref is None:
        return np.broadcast_to(np.zeros(6), (n, N_BRANCHES, 6))
    q_ref = np.asarray(q_ref, dtype=float)
    if q_ref.shape == (6,):
        q_ref = q_ref[None, None, :]
    elif q_ref.shape == (n, 6):
        q_ref = q_ref[:, None, :]
    elif q_ref.shape != (n, N_BRANCHES, 6):
        raise ValueError(f"q_ref must have shape (6,), ({n}, 6) or ({n}, 8, 6), got {q_ref.shape}")
    return np.broadcast_to(q_ref, (n, N_BRANCHES, 6))


def wrap(x: np.ndarray, center: float) -> np.ndarray:
    """Angles wrapped into the window ``[center - pi, center + pi)`` (fast when already inside).

    Each angle on its own: one already inside is returned unchanged, whatever the others are,
    so a branch solved alone has exactly its column of all eight (:meth:`OPWArm.solve`).
    """
    lo, hi = center - np.pi, center + np.pi
    if x.size and lo <= x.min() and x.max() < hi:
        return x
    return np.where((x >= lo) & (x < hi), x, (x - lo) % (2 * np.pi) + lo)


def wrap_to_window(q: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """Joint values wrapped into ``[centers - pi, centers + pi)``, any shape (..., 6)."""
    return (q - centers + np.pi) % (2 * np.pi) - np.pi + centers


def nearest_turns(q: np.ndarray, q_ref: np.ndarray, turn_joints: tuple[int, ...] = (3, 5)) -> np.ndarray:
    """Shift the turn joints of ``q`` by whole turns to lie nearest ``q_ref``.

    Parameters
    ----------
    q : array_like, shape (..., 6)
        Joint values [rad] (e.g. a :class:`BranchSolutions` ``q`` of shape (N, 8, 6)).
    q_ref : array_like, broadcastable to ``q``
        Reference joints [rad], e.g. the previous sample of a path.
    turn_joints : tuple of int
        0-based joints that may turn more than once (joints 4 and 6: ``(3, 5)``).

    Returns
    -------
    ndarray, the broadcast shape of ``q`` and ``q_ref``
        ``q`` with ``q[..., j] + 2 pi k`` nearest ``q_ref[..., j]`` for each turn joint ``j``;
        other joints unchanged. Limits are not checked.
    """
    q = np.asarray(q, dtype=float)
    q_ref = np.asarray(q_ref, dtype=float)
    if q.shape[-1:] != (6,):
        raise ValueError(f"q must have shape (..., 6), got {q.shape}")
    q = np.array(np.broadcast_to(q, np.broadcast_shapes(q.shape, q_ref.shape)))
    for j in turn_joints:
        ref_j = q_ref[..., j]
        q[..., j] += 2 * np.pi * np.round((ref_j - q[..., j]) / (2 * np.pi))
    return q


def per_branch(mask: np.ndarray, axes, shape: tuple[int, ...]) -> np.ndarray:
    """A flag over some of (N, S, E, W) (shoulders, elbows, wrists: 2, 2, 2 for every branch)
    broadcast to (N, S * E * W)."""
    return np.broadcast_to(np.expand_dims(mask, axes), shape).reshape(shape[0], -1)


def check_dh_entries(dh: np.ndarray, alpha: tuple, zero: tuple, what: str) -> None:
    """Raise :class:`KinematicsError` naming the first DH entry outside a closed form's class.

    ``alpha`` per row: a value [rad] it must have, ``"perpendicular"`` for +-90 deg or
    ``"parallel"`` for 0 or 180 deg; ``zero``: pairs of a key (``"a"``, ``"d"``) and the rows
    where it must be 0.
    """
    for i, want in enumerate(alpha):
        got = dh[i, 1]
        if isinstance(want, str):
            bad = abs(np.cos(got)) > 1e-12 if want == "perpendicular" else abs(np.sin(got)) > 1e-12
            if bad:
                need = "+-90 deg" if want == "perpendicular" else "0 deg (or 180 deg)"
                raise KinematicsError(f"dh[{i}].alpha is {np.degrees(got):g} deg; the closed-form IK "
                                      f"needs {need} there ({what}): use the numeric IK for this arm")
        elif abs(np.sin((got - want) / 2)) > 1e-12:
            raise KinematicsError(f"dh[{i}].alpha is {np.degrees(got):g} deg; the closed-form IK needs "
                                  f"{np.degrees(want):g} deg there ({what}): use the numeric IK for this arm")
    for key, rows in zero:
        for i in rows:
            value = dh[i, _DH_KEYS[key]]
            if abs(value) > 1e-12:
                raise KinematicsError(f"dh[{i}].{key} is {value * 1e3:g} mm; the closed-form IK needs 0 "
                                      f"({what}): use the numeric IK for this arm")


def verify_fk(dh: np.ndarray, fk: Callable[[np.ndarray], np.ndarray], family: str) -> None:
    """Prove a closed form's own forward kinematics equal the DH rows' on seeded joints (1e-9)."""
    q = np.random.default_rng(6).uniform(-np.pi, np.pi, size=(16, 6))
    gap = np.abs(fk(q) - dh_frames(dh, q)[:, 6]).max()
    if not gap <= 1e-9:
        raise KinematicsError(f"the {family} parameters read off the joint axes miss the DH forward "
                              f"kinematics by {gap:.3g}: use the numeric IK for this arm")

