"""Cartesian path geometry: lines, arcs, NURBS splines and corner blends, by arc length.

A move's path is a :class:`Segment`: position ``p(s)`` and its derivatives by arc length
``s`` in [0, L] [m], with an :class:`Orientation` attached. A continuous group of moves becomes
a :class:`CompositePath`: the segments trimmed at each zone, joined by
:class:`~controller.planner.blend.Blend` pieces (quintic Bezier, tangent and curvature
continuous, inside the zone sphere), addressed by one arc length over the whole group.

Orientation is a rotation vector curve ``r(s)`` about a reference quaternion,
``q(s) = q_ref * exp(r(s) / 2)``: for a line or an arc ``r`` is linear in s, which is exactly
Slerp (Formula 40) from start to end with the shortest arc (Formula 41); for a spline it is a
NURBS of the points' rotation vectors on the position curve's knots, so the rotation follows the
curve parameter (C2) and passes through every taught orientation. In blends the two moves'
orientations are cross-faded with a C2 weight.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from controller.errors import PlanningError
from controller.motion.nurbs import NurbsCurve
from controller.motion.rows import row_norm, row_sum
from controller.motion.rotations import (quaternion_conjugate, quaternion_multiply,
                                         quaternion_to_matrix, slerp)

_TINY = 1e-12


# --- quaternion exp / log (rotation vectors) -------------------------------------------------


def quat_exp(r: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) [rad] to unit quaternions (..., 4) ``(s, a, b, c)``."""
    r = np.asarray(r, dtype=float)
    angle = row_norm(r, keepdims=True)
    half = 0.5 * angle
    # sin(half)/angle, with its series near 0
    k = np.where(angle > 1e-8, np.sin(half) / np.where(angle > 1e-8, angle, 1.0),
                 0.5 - angle * angle / 48.0)
    return np.concatenate([np.cos(half), k * r], axis=-1)


def quat_log(q: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) to rotation vectors (..., 3) [rad], shortest arc (angle <= pi)."""
    q = np.asarray(q, dtype=float)
    q = q * np.where(q[..., :1] < 0, -1.0, 1.0)
    v = q[..., 1:]
    sin_half = row_norm(v, keepdims=True)
    angle = 2.0 * np.arctan2(sin_half, q[..., :1])
    k = np.where(sin_half > 1e-12, angle / np.where(sin_half > 1e-12, sin_half, 1.0), 2.0)
    return k * v


def relative_rotvec(q_ref: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Rotation vector of ``q_ref^-1 q`` (..., 3) [rad] (body frame of q_ref)."""
    return quat_log(quaternion_multiply(quaternion_conjugate(q_ref), q))


# --- orientation ------------------------------------------------------------------------------


class Orientation:
    """``q(s) = q_ref * exp(r(s))`` along a segment of length L [m].

    ``r`` is linear (Slerp) unless a rotation-vector curve is given. Outside [0, L] the rotation
    continues at its end rate (used only inside blends, where the weight makes it vanish).
    """

    def __init__(self, q_ref: np.ndarray, length: float, r_end: np.ndarray | None = None,
                 curve: NurbsCurve | None = None, u_of_s=None):
        self.q_ref = np.asarray(q_ref, dtype=float)
        self.length = float(length)
        self.r_end = np.zeros(3) if r_end is None else np.asarray(r_end, dtype=float)
        self.curve = curve
        self.u_of_s = u_of_s
        self.q_end = quaternion_multiply(self.q_ref, quat_exp(self.r_end))

    @classmethod
    def slerp(cls, q0: np.ndarray, q1: np.ndarray, length: float) -> "Orientation":
        """Slerp from q0 to q1 (shortest arc) uniformly over [0, length]."""
        return cls(q0, length, r_end=relative_rotvec(q0, q1))

    @property
    def angle(self) -> float:
        """Total rotation angle [rad] (linear case) or the end rotation's angle (curve case)."""
        return float(np.linalg.norm(self.rotvec(np.array([self.length]))[0]))

    def rotvec(self, s: np.ndarray) -> np.ndarray:
        """r(s) (M, 3) [rad]."""
        s = np.asarray(s, dtype=float)
        if self.curve is None:
            h = s / self.length if self.length > 0 else np.ones_like(s)
            return h[:, None] * self.r_end[None, :]
        r = self.curve.evaluate(self.u_of_s(np.clip(s, 0.0, self.length)))
        r = np.atleast_2d(r)
        # first-order extrapolation outside [0, L] (finite difference slope at the ends)
        if np.any(s < 0) or np.any(s > self.length):
            h = min(1e-4, 0.01 * self.length)
            ends = self.curve.evaluate(self.u_of_s(np.array([0.0, h, self.length - h, self.length])))
            slope0 = (ends[1] - ends[0]) / h
            slope1 = (ends[3] - ends[2]) / h
            r = np.where((s < 0)[:, None], ends[0] + s[:, None] * slope0, r)
            r = np.where((s > self.length)[:, None], ends[3] + (s - self.length)[:, None] * slope1, r)
        return r

    def quaternion(self, s: np.ndarray) -> np.ndarray:
        """q(s) (M, 4)."""
        s = np.asarray(s, dtype=float)
        if self.curve is None:                          # the motion library's Slerp
            h = s / self.length if self.length > 0 else np.ones_like(s)
            q0 = np.broadcast_to(self.q_ref, (s.shape[0], 4))
            return slerp(q0, np.broadcast_to(self.q_end, (s.shape[0], 4)), h)
        return quaternion_multiply(self.q_ref[None, :], quat_exp(self.rotvec(s)))


# --- segments -------------------------------------------------------------------------------


def by_arc_length(pu: np.ndarray, puu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A curve's first two derivatives by its parameter u, (M, 3) each, re-expressed by arc
    length s: the unit tangent p'(s) and the curvature vector p''(s) [1/m], (M, 3) each."""
    speed = row_norm(pu, keepdims=True)
    t = pu / speed
    return t, (puu - row_sum(puu * t)[:, None] * t) / speed ** 2



class Segment(ABC):
    """A curve by arc length s in [0, length] [m]; subclasses give positions and derivatives."""

    length: float
    orientation: Orientation
    kind: str = "segment"

    @abstractmethod
    def position(self, s: np.ndarray) -> np.ndarray:
        """p(s) (M, 3) [m]."""

    @abstractmethod
    def derivatives(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """p'(s) (unit tangent) and p''(s) (curvature vector) (M, 3) each."""

    def quaternion(self, s: np.ndarray) -> np.ndarray:
        return self.orientation.quaternion(s)

    def pose_parts(self, s: np.ndarray) -> np.ndarray:
        """Position and orientation side by side, (M, 7): p(s) [m] and q(s)."""
        return np.hstack([self.position(s), self.quaternion(s)])


class Line(Segment):
    """Straight line p0 → p1 (Slerp orientation by arc length)."""

    kind = "line"

    def __init__(self, p0: np.ndarray, p1: np.ndarray, orientation: Orientation):
        self.p0 = np.asarray(p0, dtype=float)
        self.p1 = np.asarray(p1, dtype=float)
        self.length = float(np.linalg.norm(self.p1 - self.p0))
        self.direction = (self.p1 - self.p0) / self.length if self.length > 0 else np.zeros(3)
        self.orientation = orientation

    def position(self, s):
        s = np.asarray(s, dtype=float)
        if self.length == 0:
            return np.broadcast_to(self.p0, (s.shape[0], 3)).copy()
        h = np.clip(s / self.length, 0.0, 1.0)[:, None]
        return (1.0 - h) * self.p0 + h * self.p1

    def derivatives(self, s):
        s = np.asarray(s, dtype=float)
        return (np.broadcast_to(self.direction, (s.shape[0], 3)).copy(), np.zeros((s.shape[0], 3)))


class Arc(Segment):
    """Circular arc from p0 through a via point to p2."""

    kind = "arc"

    def __init__(self, p0, via, p2, orientation_of_length, move: str = "", source=None):
        p0, via, p2 = (np.asarray(x, dtype=float) for x in (p0, via, p2))
        a, b = via - p0, p2 - via
        n = np.cross(a, b)
        nn = np.linalg.norm(n)
        scale = max(np.linalg.norm(a), np.linalg.norm(b), 1e-9)
        if nn < 1e-9 * scale * scale or np.linalg.norm(p2 - p0) < 1e-9:
            raise PlanningError(
                "the start, via and end points lie on one line (or the end meets the start), "
                "so they define no circle: move the via point off the line",
                reason="invalid", move=move, source=source, position=via)
        n /= nn
        # circumcentre of the triangle p0, via, p2
        c_ = p2 - p0
        ab = np.cross(via - p0, c_)
        center = p0 + (np.dot(c_, c_) * np.cross(ab, via - p0)
                       + np.dot(via - p0, via - p0) * np.cross(c_, ab)) / (2.0 * np.dot(ab, ab))
        self.center = center
        self.radius = float(np.linalg.norm(p0 - center))
        self.normal = n
        self.e1 = (p0 - center) / self.radius
        self.e2 = np.cross(n, self.e1)
        d2 = p2 - center
        self.angle = float(np.arctan2(np.dot(d2, self.e2), np.dot(d2, self.e1)) % (2 * np.pi))
        self.length = self.radius * self.angle
        self.p0, self.via, self.p2 = p0, via, p2
        self.orientation = orientation_of_length(self.length)

    def position(self, s):
        phi = np.asarray(s, dtype=float) / self.radius
        return self.center + self.radius * (np.cos(phi)[:, None] * self.e1
                                            + np.sin(phi)[:, None] * self.e2)

    def derivatives(self, s):
        phi = np.asarray(s, dtype=float) / self.radius
        c, sn = np.cos(phi)[:, None], np.sin(phi)[:, None]
        return -sn * self.e1 + c * self.e2, -(c * self.e1 + sn * self.e2) / self.radius


class Spline(Segment):
    """A NURBS position curve by arc length (the motion library's u(s) inverse)."""

    kind = "spline"

    def __init__(self, curve: NurbsCurve, orientation_curve: NurbsCurve, q_ref: np.ndarray):
        self.curve = curve
        self._last = None
        self.length = float(curve.total_length)
        self.orientation = Orientation(q_ref, self.length, curve=orientation_curve,
                                       u_of_s=self.param)
        # both curves as one on their common knots: a pose's position and rotation vector from
        # one evaluation of the basis (each coordinate exactly as its own curve gives it)
        o = orientation_curve
        same = (o.degree == curve.degree and o.points.shape[0] == curve.points.shape[0]
                and np.array_equal(o.knots, curve.knots) and np.array_equal(o.weights, curve.weights))
        self._both = NurbsCurve(np.hstack([curve.points, o.points]), degree=curve.degree,
                                weights=curve.weights, knots=curve.knots) if same else None

    def param(self, s: np.ndarray) -> np.ndarray:
        """u(s) by the motion library's inverse; the last answer is kept, since position,
        orientation and curvature of the same samples are asked for one after the other."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        last = self._last
        if last is not None and last[0].shape == s.shape and np.array_equal(last[0], s):
            return last[1]
        u = self.curve.param_at_length(s)
        self._last = (s, u)
        return u

    def position(self, s):
        return np.atleast_2d(self.curve.evaluate(self.param(s)))

    def derivatives(self, s):
        d = self.curve.derivatives(self.param(s), 2)
        return by_arc_length(d[1], d[2])

    def pose_parts(self, s):
        s = np.asarray(s, dtype=float)
        if self._both is None or np.any(s < 0) or np.any(s > self.length):
            return super().pose_parts(s)          # (outside [0, L]: the extrapolated rotation)
        both = np.atleast_2d(self._both.evaluate(self.param(s)))
        r = np.ascontiguousarray(both[:, 3:])
        q = quaternion_multiply(self.orientation.q_ref[None, :], quat_exp(r))
        return np.hstack([both[:, :3], q])


class Trimmed(Segment):
    """The part [s0, s1] of a segment, re-addressed from 0."""

    def __init__(self, base: Segment, s0: float, s1: float):
        self.base, self.s0, self.s1 = base, float(s0), float(s1)
        self.length = self.s1 - self.s0
        self.kind = base.kind

    def position(self, s):
        return self.base.position(self.s0 + np.asarray(s, dtype=float))

    def derivatives(self, s):
        return self.base.derivatives(self.s0 + np.asarray(s, dtype=float))

    def quaternion(self, s):
        return self.base.quaternion(self.s0 + np.asarray(s, dtype=float))

    def pose_parts(self, s):
        return self.base.pose_parts(self.s0 + np.asarray(s, dtype=float))


class Rotation(Segment):
    """A pure re-orientation at a fixed position (zero-length MOVL), timed by its angle.

    Its arc-length coordinate is ``rho * angle`` (``rho`` [m/rad]), so the planner's path
    machinery runs unchanged; its TCP speed is zero.
    """

    kind = "rotation"

    def __init__(self, p: np.ndarray, q0: np.ndarray, q1: np.ndarray, rho: float):
        self.p = np.asarray(p, dtype=float)
        angle = float(np.linalg.norm(relative_rotvec(q0, q1)))
        self.angle = angle
        self.rho = float(rho)
        self.length = rho * angle
        self.orientation = Orientation.slerp(q0, q1, self.length)

    def position(self, s):
        return np.broadcast_to(self.p, (np.asarray(s).shape[0], 3)).copy()

    def derivatives(self, s):
        z = np.zeros((np.asarray(s).shape[0], 3))
        return z, z.copy()


# --- the composite path of a continuous group ------------------------------------------------


class CompositePath:
    """Segments joined end to end, addressed by one arc length s in [0, length] [m].

    ``owners[i]`` is the index of the move (in the group) each piece belongs to; blends belong
    to the move they lead into.
    """

    def __init__(self, pieces: list[Segment], owners: list[int]):
        self.pieces = pieces
        self.owners = np.asarray(owners, dtype=int)
        lengths = np.array([p.length for p in pieces])
        self.starts = np.concatenate([[0.0], np.cumsum(lengths)])
        self.length = float(self.starts[-1])
        self._last_quaternion: tuple[np.ndarray, np.ndarray] | None = None

    def _split(self, s: np.ndarray):
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        k = np.clip(np.searchsorted(self.starts, s, side="right") - 1, 0, len(self.pieces) - 1)
        return s, k

    def _gather(self, s: np.ndarray, fn, width: int) -> np.ndarray:
        s, k = self._split(s)
        out = np.empty((s.shape[0], width))
        present = np.flatnonzero(np.bincount(k, minlength=len(self.pieces)))
        if present.size == 1:                   # all on one piece: no selection to make
            out[:] = fn(self.pieces[present[0]], s - self.starts[present[0]])
            return out
        for i in present:
            sel = k == i
            out[sel] = fn(self.pieces[i], s[sel] - self.starts[i])
        return out

    def position(self, s: np.ndarray) -> np.ndarray:
        """p(s) (M, 3) [m]."""
        return self._gather(s, lambda p, x: p.position(x), 3)

    def quaternion(self, s: np.ndarray) -> np.ndarray:
        """Orientation (M, 4) ``(s, a, b, c)``, read only: the last answer (or the last
        :meth:`pose`'s) is kept, since the IK grid's poses and its orientation-speed limit are
        asked for the same samples one after the other."""
        s = np.asarray(s, dtype=float)
        last = self._last_quaternion
        if last is not None and last[0].shape == s.shape and np.array_equal(last[0], s):
            return last[1]
        return self._keep(s, self._gather(s, lambda p, x: p.quaternion(x), 4))

    def _keep(self, s: np.ndarray, quaternions: np.ndarray) -> np.ndarray:
        quaternions.flags.writeable = False
        self._last_quaternion = (s.copy(), quaternions)
        return quaternions

    def pose(self, s: np.ndarray) -> np.ndarray:
        """``world2tcp`` (M, 4, 4) [m]."""
        s = np.asarray(s, dtype=float)
        parts = self._gather(s, lambda p, x: p.pose_parts(x), 7)
        quaternions = self._keep(s, np.ascontiguousarray(parts[:, 3:]))
        T = np.zeros((s.shape[0], 4, 4))
        T[:, :3, :3] = quaternion_to_matrix(quaternions)
        T[:, :3, 3] = parts[:, :3]
        T[:, 3, 3] = 1.0
        return T

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """|p''(s)| (M,) [1/m]."""
        return self._gather(s, lambda p, x: row_norm(p.derivatives(x)[1], keepdims=True),
                            1)[:, 0]

    def owner(self, s: np.ndarray) -> np.ndarray:
        """Move index (in the group) at each s (M,)."""
        _, k = self._split(s)
        return self.owners[k]

    def piece_edges(self) -> np.ndarray:
        """Arc length at every piece boundary (K+1,) [m]."""
        return self.starts.copy()
