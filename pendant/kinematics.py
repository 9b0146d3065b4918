"""The arm's link polyline for drawing, from the DH rows ``get_robot`` reports (mm, deg).

Only for the 3D wireframe: the controller owns the real kinematics; this draws what it says.
Standard DH (seed Formula 55): ``T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``,
``theta_i = q_i + offset_i``.
"""

from __future__ import annotations

import numpy as np


def _rpy_matrix(pose: np.ndarray) -> np.ndarray:
    """(6,) x y z mm, rx ry rz deg (RPY Z-Y-X) -> (4, 4) homogeneous, mm."""
    rx, ry, rz = np.radians(pose[3:6])
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    T = np.eye(4)
    T[:3, :3] = [
        [cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
        [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
        [-sy, cy * sx, cy * cx],
    ]
    T[:3, 3] = pose[:3]
    return T


def link_points(dh: np.ndarray, q_deg: np.ndarray, base: np.ndarray | None = None, tool: np.ndarray | None = None) -> np.ndarray:
    """Corner points of the arm's stick figure.

    Parameters
    ----------
    dh : (6, 4) rows ``(a mm, alpha deg, d mm, offset deg)``
    q_deg : (6,) joint values in degrees
    base, tool : (6,) poses ``x y z rx ry rz`` (mm, deg), optional

    Returns
    -------
    (2 n + 2, 3) points in mm: the base, then per link the point after ``d`` and after ``a``,
    then the TCP.
    """
    dh = np.asarray(dh, dtype=float)
    q = np.asarray(q_deg, dtype=float)
    if dh.ndim != 2 or dh.shape[1] != 4:
        raise ValueError(f"dh must have shape (n, 4), got {dh.shape}")
    if q.shape != (dh.shape[0],):
        raise ValueError(f"q_deg must have shape ({dh.shape[0]},), got {q.shape}")
    T = _rpy_matrix(np.asarray(base, dtype=float)) if base is not None else np.eye(4)
    pts = [T[:3, 3].copy()]
    for (a, alpha, d, offset), qi in zip(dh, q):
        th, al = np.radians(qi + offset), np.radians(alpha)
        Tz = np.eye(4)
        Tz[:3, :3] = [[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]]
        Tz[2, 3] = d
        T = T @ Tz
        pts.append(T[:3, 3].copy())
        Tx = np.eye(4)
        Tx[0, 3] = a
        Tx[1:3, 1:3] = [[np.cos(al), -np.sin(al)], [np.sin(al), np.cos(al)]]
        T = T @ Tx
        pts.append(T[:3, 3].copy())
    if tool is not None:
        T = T @ _rpy_matrix(np.asarray(tool, dtype=float))
    pts.append(T[:3, 3].copy())
    return np.array(pts)


def tcp_frame(dh: np.ndarray, q_deg: np.ndarray) -> np.ndarray:
    """(4, 4) flange pose in mm for the triad at the tip (same chain as :func:`link_points`)."""
    dh = np.asarray(dh, dtype=float)
    T = np.eye(4)
    for (a, alpha, d, offset), qi in zip(dh, np.asarray(q_deg, dtype=float)):
        th, al = np.radians(qi + offset), np.radians(alpha)
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
        T = T @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])
    return T
