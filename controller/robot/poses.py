"""The one check of a pose argument: shape, finite, rigid. Done once per public IK call.

:meth:`RobotModel.ik_all <controller.robot.model.RobotModel.ik_all>` and the other IK
entry points call :func:`checked_poses` on what they are given, then hand the checked
``(N, 4, 4)`` array to the solvers behind them, which check nothing again. The rigidity test is
written out per entry of ``R^T R`` (numpy's stacked 3x3 ``matmul`` costs several times more) and
in plain floats for one pose (numpy's per-call overhead dominates a 4x4); only a pose that fails
is looked at again to say which one and by how much.
"""

from __future__ import annotations

import math

import numpy as np

RIGID_TOL = 1e-6
"""Largest accepted deviation of a pose from a rigid transform (``|R^T R - I|``, last row)."""

_EYE4 = np.eye(4)


def checked_poses(T, name: str = "T") -> tuple[np.ndarray, bool]:
    """``world2tcp`` pose(s) (4, 4) or (N, 4, 4) [m] as an (N, 4, 4) float array.

    Returns
    -------
    poses : ndarray, shape (N, 4, 4)
    single : bool
        True when one (4, 4) pose was given (N = 1).

    Raises
    ------
    ValueError
        for another shape, a NaN or infinite entry, or a pose that is not a rigid transform
        (rotation not orthonormal or last row not ``[0 0 0 1]`` to :data:`RIGID_TOL`), naming the
        pose (``T[i]``) and the size of the defect.
    """
    T = np.asarray(T, dtype=float)
    if T.shape == (4, 4):
        T, single = T[None], True
    elif T.ndim == 3 and T.shape[1:] == (4, 4):
        single = False
    else:
        raise ValueError(f"{name} must be a (4, 4) or (N, 4, 4) world2tcp pose, got shape {T.shape}")
    ok = _one_pose_ok(T[0]) if single else _poses_ok(T)
    if not ok:
        _raise_defect(T, single, name)
    return T, single


def _one_pose_ok(T: np.ndarray) -> bool:
    """Finite and rigid to RIGID_TOL, one (4, 4) pose in plain floats."""
    (r00, r01, r02, x), (r10, r11, r12, y), (r20, r21, r22, z), (l0, l1, l2, l3) = T.tolist()
    off = (r00 * r00 + r10 * r10 + r20 * r20 - 1.0, r01 * r01 + r11 * r11 + r21 * r21 - 1.0,
           r02 * r02 + r12 * r12 + r22 * r22 - 1.0, r00 * r01 + r10 * r11 + r20 * r21,
           r00 * r02 + r10 * r12 + r20 * r22, r01 * r02 + r11 * r12 + r21 * r22,
           l0, l1, l2, l3 - 1.0)
    # every entry reaches ``off`` or the translation, so a NaN or an infinity shows here
    if not all(map(math.isfinite, off + (x, y, z))):
        return False
    return max(map(abs, off)) <= RIGID_TOL


def _poses_ok(T: np.ndarray) -> bool:
    """Finite and rigid to RIGID_TOL, N poses (N, 4, 4), one reduction per Gram entry."""
    if not np.all(np.isfinite(T)):
        return False
    cols = [[T[:, i, k] for i in range(3)] for k in range(3)]     # cols[k][i] = R[:, i, k]
    for u in range(3):
        for v in range(u, 3):
            g = cols[u][0] * cols[v][0] + cols[u][1] * cols[v][1] + cols[u][2] * cols[v][2]
            if u == v:
                g -= 1.0
            if np.abs(g).max() > RIGID_TOL:
                return False
    return bool(np.abs(T[:, 3] - _EYE4[3]).max() <= RIGID_TOL)


def _raise_defect(T: np.ndarray, single: bool, name: str) -> None:
    """Say which pose is not finite or not rigid, and by how much."""
    if not np.all(np.isfinite(T)):
        raise ValueError(f"{name} contains NaN or infinite values")
    R = T[:, :3, :3]
    defect = np.abs(np.swapaxes(R, 1, 2) @ R - _EYE4[:3, :3]).max(axis=(1, 2))
    defect = np.maximum(defect, np.abs(T[:, 3] - _EYE4[3]).max(axis=1))
    i = int(np.argmax(defect))
    where = name if single else f"{name}[{i}]"
    raise ValueError(f"{where} is not a rigid transform (rotation not orthonormal or last "
                     f"row not [0 0 0 1], off by {defect[i]:.3g}): build it with "
                     "controller.motion.rotations.pose_to_matrix")
