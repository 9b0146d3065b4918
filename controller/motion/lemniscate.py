"""The seed paper's test path: Bernoulli's lemniscate and its 316 control vertices (Section 5).

docs/robot.md: in the plane x = 420 mm, centred at (y, z) = (0, 715) mm, half-width 100 mm,
``y = a cos t / (1 + sin² t)``, ``z = z0 + a sin t cos t / (1 + sin² t)``, t in [0, 2π]
(the reading of Formula 65 that matches Table 2's point order). 316 control vertices
i = 0..315 at ``t = 2π i / 315`` (so the first and last coincide), orientation
``rx = 0, ry = 90° i/316, rz = -90° i/316``. All lengths here are in metres, angles in radians.
"""

from __future__ import annotations

import numpy as np

CENTRE = np.array([0.420, 0.0, 0.715])   # m
HALF_WIDTH = 0.100                         # m
N_VERTICES = 316


def lemniscate_points(t) -> np.ndarray:
    """Points of the lemniscate at parameter t [rad], any shape → shape + (3,) [m]."""
    t = np.asarray(t, dtype=float)
    den = 1.0 + np.sin(t) ** 2
    y = HALF_WIDTH * np.cos(t) / den
    z = HALF_WIDTH * np.sin(t) * np.cos(t) / den
    return np.stack([np.full_like(t, CENTRE[0]), CENTRE[1] + y, CENTRE[2] + z], axis=-1)


def lemniscate_length(n: int = 200_000) -> float:
    """Length of the exact lemniscate [m] (composite Gauss-Legendre; ≈ 0.52441 m)."""
    x, w = np.polynomial.legendre.leggauss(16)
    edges = np.linspace(0.0, 2 * np.pi, n // 16 + 1)
    h = np.diff(edges)
    t = edges[:-1, None] + 0.5 * h[:, None] * (x + 1.0)
    # the derivative in closed form: d/dt of (cos t, sin t cos t) / (1 + sin² t)
    s, c = np.sin(t), np.cos(t)
    den = 1.0 + s * s
    dy = HALF_WIDTH * (-s * den - c * 2 * s * c) / den ** 2
    dz = HALF_WIDTH * ((c * c - s * s) * den - s * c * 2 * s * c) / den ** 2
    speed = np.hypot(dy, dz)
    return float(np.sum(0.5 * h[:, None] * w * speed))


def lemniscate_control_vertices(n: int = N_VERTICES) -> tuple[np.ndarray, np.ndarray]:
    """The paper's control vertices: positions (n, 3) [m] and RPY ``(rx, ry, rz)`` (n, 3) [rad]."""
    if n < 4:
        raise ValueError(f"need at least 4 control vertices for a cubic, got {n}")
    i = np.arange(n)
    positions = lemniscate_points(2 * np.pi * i / (n - 1))
    rpy = np.stack([np.zeros(n), np.radians(90.0) * i / n, -np.radians(90.0) * i / n], axis=1)
    return positions, rpy
