"""Boundary checks of the calibration functions: shapes, finiteness, rigid poses.

Every public function of :mod:`controller.teach` checks what it is given once, here, and says
which argument is wrong and what shape it had, so a caller's mistake never turns into a silently
wrong tool.
"""

from __future__ import annotations

import numpy as np

from controller.robot.poses import checked_poses

#: Most touches one calibration accepts (a person touches a handful; this bounds the work).
MAX_POINTS = 1000


def stack_of_poses(T, name: str, least: int) -> np.ndarray:
    """``T`` as an (N, 4, 4) stack of rigid transforms [m] with ``least <= N <= MAX_POINTS``."""
    arr = np.asarray(T, dtype=float)
    if arr.ndim != 3 or arr.shape[1:] != (4, 4):
        raise ValueError(f"{name} must be an (N, 4, 4) stack of poses, got shape {arr.shape}")
    if not least <= len(arr) <= MAX_POINTS:
        raise ValueError(f"{name} needs {least} to {MAX_POINTS} poses, got {len(arr)}")
    poses, _ = checked_poses(arr, name)
    return poses


def one_pose(T, name: str) -> np.ndarray:
    """``T`` as one rigid (4, 4) transform [m]."""
    arr = np.asarray(T, dtype=float)
    if arr.shape != (4, 4):
        raise ValueError(f"{name} must be one (4, 4) pose, got shape {arr.shape}")
    poses, _ = checked_poses(arr, name)
    return poses[0]


def point(p, name: str) -> np.ndarray:
    """``p`` as one finite (3,) position [m]."""
    arr = np.asarray(p, dtype=float)
    if arr.shape != (3,):
        raise ValueError(f"{name} must be a position of shape (3,), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} has a NaN or infinite coordinate: {arr.tolist()}")
    return arr


def points(p, name: str) -> np.ndarray:
    """``p`` as finite (M, 3) positions [m], ``M <= MAX_POINTS`` (M may be 0)."""
    arr = np.asarray(p, dtype=float)
    if arr.size == 0:
        return np.zeros((0, 3))
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must be positions of shape (M, 3), got shape {arr.shape}")
    if len(arr) > MAX_POINTS:
        raise ValueError(f"{name} holds {len(arr)} positions, at most {MAX_POINTS} are accepted")
    bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
    if len(bad):
        raise ValueError(f"{name}[{bad[0]}] has a NaN or infinite coordinate")
    return arr
