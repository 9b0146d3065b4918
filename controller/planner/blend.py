"""Corner blends: a quintic Bezier from the trimmed end of one segment to the trimmed start
of the next, inside the zone sphere, addressed by arc length like any other segment.

Position, tangent and curvature match both neighbours (G2). The arc length of the Bezier is
tabulated by 8-point Gauss-Legendre on 48 parameter intervals and inverted by Newton; the two
moves' orientations are cross-faded with a C2 weight (:func:`smoothstep5`).
"""

from __future__ import annotations

import math

import numpy as np

from controller.motion.rotations import slerp
from controller.planner.geometry import Segment, by_arc_length

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def _comb_row(n: int) -> np.ndarray:
    return np.array([math.comb(n, i) for i in range(n + 1)], dtype=float)


def _bezier(ctrl: np.ndarray, u: np.ndarray, order: int) -> np.ndarray:
    """Derivative ``order`` of a Bezier curve with control points (n+1, 3) at u (M,)."""
    pts = ctrl
    n = ctrl.shape[0] - 1
    factor = 1.0
    for _ in range(order):
        pts = np.diff(pts, axis=0)
        factor *= n
        n -= 1
    k = np.arange(n + 1)
    basis = _comb_row(n) * u[:, None] ** k * (1.0 - u[:, None]) ** (n - k)
    return factor * basis @ pts


def smoothstep5(x: np.ndarray) -> np.ndarray:
    """C2 step 0 → 1 on [0, 1] (zero first and second derivatives at both ends)."""
    x = np.clip(x, 0.0, 1.0)
    return x ** 3 * (10.0 + x * (-15.0 + 6.0 * x))


class Blend(Segment):
    """Quintic Bezier from the trimmed end of A to the trimmed start of B, inside the zone.

    Position, tangent and curvature match both neighbours (G2); every control point lies within
    ``radius`` of the corner for line-line corners, so the blend stays in the zone sphere
    (checked on samples for curved neighbours, shrinking the handles if needed).
    """

    kind = "blend"

    def __init__(self, a: Segment, a_trim: float, b: Segment, b_trim: float, corner: np.ndarray,
                 radius: float):
        self.a, self.b = a, b
        self.a_s0 = a.length - a_trim          # where the blend leaves A (in A's arc length)
        self.b_s1 = b_trim                     # where it joins B
        p0 = a.position(np.array([self.a_s0]))[0]
        p5 = b.position(np.array([self.b_s1]))[0]
        t0, k0 = (x[0] for x in a.derivatives(np.array([self.a_s0])))
        t1, k1 = (x[0] for x in b.derivatives(np.array([self.b_s1])))
        self.corner = np.asarray(corner, dtype=float)
        self.radius = float(radius)
        for shrink in (1.0, 0.85, 0.7, 0.55, 0.4, 0.25):
            lam0, lam1 = 2.5 * a_trim * shrink, 2.5 * b_trim * shrink
            ctrl = np.array([
                p0, p0 + lam0 * t0 / 5.0, p0 + 2.0 * lam0 * t0 / 5.0 + lam0 ** 2 * k0 / 20.0,
                p5 - 2.0 * lam1 * t1 / 5.0 + lam1 ** 2 * k1 / 20.0, p5 - lam1 * t1 / 5.0, p5])
            self.ctrl = ctrl
            self._build_table()
            pts = self.position(np.linspace(0.0, self.length, 64))
            if np.max(np.linalg.norm(pts - self.corner, axis=1)) <= self.radius * (1 + 1e-9):
                break
        qa_s0 = self.a_s0
        self._qa = lambda s: a.quaternion(qa_s0 + s)
        self._qb = lambda s: b.quaternion(self.b_s1 - self.length + s)
        self.orientation = None  # type: ignore[assignment]

    def _build_table(self, n: int = 48) -> None:
        edges = np.linspace(0.0, 1.0, n + 1)
        mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
        u = (mid[:, None] + half[:, None] * _GL_X[None, :]).ravel()
        speed = np.linalg.norm(_bezier(self.ctrl, u, 1), axis=1).reshape(n, -1)
        seg = half * (speed @ _GL_W)
        self._u_edges = edges
        self._s_edges = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(self._s_edges[-1])

    def param(self, s: np.ndarray) -> np.ndarray:
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        u = np.interp(s, self._s_edges, self._u_edges)
        for _ in range(4):                               # Newton on s(u) = s
            k = np.clip(np.searchsorted(self._u_edges, u, side="right") - 1, 0,
                        len(self._u_edges) - 2)
            ua = self._u_edges[k]
            # arc length from the edge to u by 8-point Gauss-Legendre
            half = 0.5 * (u - ua)
            nodes = (ua + half)[:, None] + half[:, None] * _GL_X[None, :]
            sp = np.linalg.norm(_bezier(self.ctrl, nodes.ravel(), 1), axis=1).reshape(nodes.shape)
            s_u = self._s_edges[k] + half * (sp @ _GL_W)
            du = (s_u - s) / np.linalg.norm(_bezier(self.ctrl, u, 1), axis=1)
            u = np.clip(u - du, 0.0, 1.0)
        return u

    def position(self, s):
        return _bezier(self.ctrl, self.param(s), 0)

    def derivatives(self, s):
        u = self.param(s)
        return by_arc_length(_bezier(self.ctrl, u, 1), _bezier(self.ctrl, u, 2))

    def quaternion(self, s):
        s = np.asarray(s, dtype=float)
        qa, qb = self._qa(s), self._qb(s)
        w = smoothstep5(s / self.length)
        return slerp(qa, qb, w)
