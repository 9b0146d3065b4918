"""Standard Denavit-Hartenberg link transforms (Formula 55), the one FK kernel of the robot files."""

from __future__ import annotations

import numpy as np


def dh_transforms(dh: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Link transforms of standard DH rows (Formula 55).

    Parameters
    ----------
    dh : ndarray, shape (6, 4)
        ``a, alpha, d, offset`` per joint [m, rad].
    q : ndarray, shape (N, 6)
        Joint values [rad].

    Returns
    -------
    ndarray, shape (N, 6, 4, 4)
        ``T_{i-1,i}`` for each joint.
    """
    a, alpha, d, offset = dh.T
    theta = q + offset
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    T = np.zeros(q.shape + (4, 4))
    T[..., 0, 0] = ct
    T[..., 0, 1] = -st * ca
    T[..., 0, 2] = st * sa
    T[..., 0, 3] = a * ct
    T[..., 1, 0] = st
    T[..., 1, 1] = ct * ca
    T[..., 1, 2] = -ct * sa
    T[..., 1, 3] = a * st
    T[..., 2, 1] = sa
    T[..., 2, 2] = ca
    T[..., 2, 3] = d
    T[..., 3, 3] = 1.0
    return T


def dh_frames(dh: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``base2frame_i`` for i = 0 (base, the identity) .. 6 (flange), (N, 6) → (N, 7, 4, 4)."""
    links = dh_transforms(dh, q)
    frames = np.empty((q.shape[0], 7, 4, 4))
    frames[:, 0] = np.eye(4)
    for i in range(6):
        frames[:, i + 1] = frames[:, i] @ links[:, i]
    return frames
