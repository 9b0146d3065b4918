"""NURBS curves (seed paper Section 2.1, Formulas 6-12 and 66), vectorised over arrays of u.

A :class:`NurbsCurve` of degree p has control points ``P_i`` (n+1 of any dimension), weights
``w_i > 0`` and a clamped knot vector on [0, 1]. Evaluation works in homogeneous coordinates
``(w P, w)``: the B-spline basis functions and their derivatives (Piegl & Tiller's algorithm
A2.3, run on all u at once) give the derivatives of the weighted curve A(u) and of w(u), and the
rational derivatives follow from ``C^(k) = (A^(k) - Σ_{i=1..k} C(k,i) w^(i) C^(k-i)) / w``.

Two ways to build a path from taught points:

- :meth:`NurbsCurve.from_control_points` is the paper's: the points are the control vertices
  and the knots are clamped uniform. The curve passes through the first and last point only.
- :meth:`NurbsCurve.interpolate` is global interpolation: the curve passes through every
  point, which is what a person teaching points expects. Its parameters are centripetal by
  default (``|Q_k - Q_{k-1}|^0.5``, Lee 1989): unlike chord length it keeps the curve from
  overshooting and looping where spacing changes abruptly or the path turns sharply, and on
  evenly spaced points it coincides with chord length (and both beat uniform parameters, which
  ignore geometry). On a taught pick-and-place corner it strays 25 mm from the polyline of the
  points where chord length strays 85 mm (tested). ``parametrization="chord"`` is available.

Arc length (:mod:`controller.motion.arclength` does the work) is exposed as :meth:`length`,
:meth:`arc_length` and the inverse map :meth:`param_at_length`.
Units: those of the points (m for paths); u is dimensionless in [0, 1].
"""

from __future__ import annotations

from functools import cached_property
from math import comb

import numpy as np
from scipy.linalg import solve_banded

from controller.errors import CurveError
from controller.motion.rows import row_norm


def clamped_uniform_knots(n_points: int, degree: int) -> np.ndarray:
    """Clamped uniform knots ``[0]*(p+1), 1/(n-p+1), ..., 1*(p+1)`` for n+1 = n_points, (n+p+2,)."""
    if n_points < degree + 1:
        raise CurveError(f"a degree-{degree} curve needs at least {degree + 1} control points, "
                         f"got {n_points}")
    inner = np.linspace(0.0, 1.0, n_points - degree + 1)
    return np.concatenate([np.zeros(degree), inner, np.ones(degree)])


def _all_basis(knots: np.ndarray, p: int, span: np.ndarray, u: np.ndarray,
               top: int | None = None) -> np.ndarray:
    """Non-zero basis functions of every degree 0..p (or 0..top) at u (Cox-de Boor, P&T
    A2.2/A2.3).

    Returns ``N`` of shape (p+1, p+1, M) with ``N[r, d] = N_{span-d+r, d}(u)`` for r <= d
    (the upper triangle; the rest is unused). Rows are contiguous in M for speed.
    """
    m = u.shape[0]
    left = np.empty((p + 1, m))
    right = np.empty((p + 1, m))
    N = np.zeros((p + 1, p + 1, m))
    N[0, 0] = 1.0
    for j in range(1, (p if top is None else top) + 1):
        left[j] = u - knots[span + 1 - j]
        right[j] = knots[span + j] - u
        saved = np.zeros(m)
        for r in range(j):
            temp = N[r, j - 1] / (right[r + 1] + left[j - r])
            N[r, j] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        N[j, j] = saved
    return N


class NurbsCurve:
    """A clamped NURBS curve on u in [0, 1].

    Parameters
    ----------
    points : array_like, shape (n+1, dim)
        Control points (any dimension >= 1), in the caller's units (m for paths).
    degree : int, default 3
        p >= 1; needs n+1 >= p+1 points.
    weights : array_like, shape (n+1,), optional
        Positive weights (default all 1: a non-rational B-spline).
    knots : array_like, shape (n+p+2,), optional
        Non-decreasing, clamped (p+1 equal knots at each end), mapped to [0, 1].
        Default: clamped uniform (Section 2.1).
    """

    def __init__(self, points, degree: int = 3, weights=None, knots=None):
        P = np.asarray(points, dtype=float)
        if P.ndim == 1:
            P = P[:, None]
        if P.ndim != 2 or P.shape[0] < 1:
            raise CurveError(f"points must have shape (n+1, dim), got {np.shape(points)}")
        if not np.all(np.isfinite(P)):
            bad = int(np.nonzero(~np.all(np.isfinite(P), axis=1))[0][0])
            raise CurveError(f"point {bad} is not finite: {P[bad].tolist()}")
        if int(degree) != degree or degree < 1:
            raise CurveError(f"degree must be an integer >= 1, got {degree!r}")
        p = int(degree)
        n1 = P.shape[0]
        W = np.ones(n1) if weights is None else np.asarray(weights, dtype=float)
        if W.shape != (n1,):
            raise CurveError(f"weights must have shape ({n1},) (one per point), got {W.shape}")
        if not np.all(W > 0) or not np.all(np.isfinite(W)):
            bad = int(np.nonzero(~(W > 0) | ~np.isfinite(W))[0][0])
            raise CurveError(f"weight {bad} must be positive and finite, got {float(W[bad])!r}")
        if knots is None:
            U = clamped_uniform_knots(n1, p)
        else:
            U = np.asarray(knots, dtype=float)
            if U.shape != (n1 + p + 1,):
                raise CurveError(f"knots must have shape ({n1 + p + 1},) for {n1} points of "
                                 f"degree {p}, got {U.shape}")
            if np.any(np.diff(U) < 0):
                bad = int(np.nonzero(np.diff(U) < 0)[0][0])
                raise CurveError(f"knots must be non-decreasing; knot {bad + 1} ({float(U[bad + 1])!r}) "
                                 f"< knot {bad} ({float(U[bad])!r})")
            if np.any(U[:p + 1] != U[0]) or np.any(U[-p - 1:] != U[-1]) or U[-1] <= U[0]:
                raise CurveError(f"knots must be clamped: the first and last {p + 1} knots equal "
                                 f"and distinct, got {U.tolist()}")
            inner_mult = np.unique(U[p + 1:-p - 1], return_counts=True)[1]
            if inner_mult.size and inner_mult.max() > p:
                raise CurveError(f"an inner knot repeats {inner_mult.max()} times; at most "
                                 f"{p} keeps the curve connected")
            U = (U - U[0]) / (U[-1] - U[0])
        if n1 < p + 1:
            raise CurveError(f"a degree-{p} curve needs at least {p + 1} points, got {n1}")
        self.points = P
        self.weights = W
        self.knots = U
        self.degree = p
        self.dim = P.shape[1]
        self._Pw = np.concatenate([P * W[:, None], W[:, None]], axis=1)
        self._rational = not np.all(W == W[0])
        self.params: np.ndarray | None = None   # (n+1,) parameters of the points, if interpolated

    # --- constructors ---------------------------------------------------------------------

    @classmethod
    def from_control_points(cls, points, degree: int = 3, weights=None) -> "NurbsCurve":
        """The paper's mode: points (n+1, dim) are control vertices, knots clamped uniform.

        The degree is lowered to n when fewer than degree+1 points are given (two points make
        a line), so any taught sequence of two or more points gives a curve.
        """
        P = np.asarray(points, dtype=float)
        if P.ndim != 2 or P.shape[0] < 2:
            raise CurveError(f"points must have shape (n+1, dim) with n+1 >= 2, got {P.shape}")
        return cls(P, degree=min(int(degree), P.shape[0] - 1), weights=weights)

    @classmethod
    def interpolate(cls, points, degree: int = 3,
                    parametrization: str = "centripetal") -> "NurbsCurve":
        """Global interpolation: a non-rational curve passing through every point (P&T A9.1).

        Parameters
        ----------
        points : array_like, shape (n+1, dim), n+1 >= 2; consecutive points must differ.
        degree : int, lowered to n if fewer than degree+1 points are given.
        parametrization : ``"centripetal"`` (default, see the module docstring) or ``"chord"``.

        The curve passes through ``points[k]`` at parameter ``curve.params[k]``.
        """
        Q = np.asarray(points, dtype=float)
        if Q.ndim != 2 or Q.shape[0] < 2:
            raise CurveError(f"points must have shape (n+1, dim) with n+1 >= 2, got {Q.shape}")
        if parametrization not in ("centripetal", "chord"):
            raise CurveError(f"parametrization must be 'centripetal' or 'chord', "
                             f"got {parametrization!r}")
        n1 = Q.shape[0]
        p = min(int(degree), n1 - 1)
        chords = np.linalg.norm(np.diff(Q, axis=0), axis=1)
        if np.any(chords <= 1e-12 * max(chords.max(), 1e-300)):
            k = int(np.argmax(chords <= 1e-12 * max(chords.max(), 1e-300)))
            raise CurveError(f"points {k} and {k + 1} coincide ({Q[k].tolist()}); a curve "
                             f"through them has no direction there: remove the repeated point")
        steps = np.sqrt(chords) if parametrization == "centripetal" else chords
        ubar = np.concatenate([[0.0], np.cumsum(steps)]) / steps.sum()
        ubar[-1] = 1.0
        # knots by averaging (P&T 9.8): each inner knot is the mean of p consecutive parameters
        inner = np.array([ubar[j:j + p].mean() for j in range(1, n1 - p)])
        U = np.concatenate([np.zeros(p + 1), inner, np.ones(p + 1)])
        span = _find_span(U, p, n1 - 1, ubar)
        basis = _all_basis(U, p, span, ubar)[:, p, :].T
        # the collocation matrix is banded (semi-bandwidth < p, P&T 9.2.1): solve it as such
        rows = np.repeat(np.arange(n1)[:, None], p + 1, axis=1)
        cols = span[:, None] - p + np.arange(p + 1)
        lower, upper = int(np.max(rows - cols)), int(np.max(cols - rows))
        ab = np.zeros((lower + upper + 1, n1))
        ab[upper + rows - cols, cols] = basis
        try:
            P = solve_banded((lower, upper), ab, Q)
        except np.linalg.LinAlgError as err:
            raise CurveError(f"interpolation through these {n1} points is singular ({err}); "
                             f"remove near-duplicate points") from err
        curve = cls(P, degree=p, knots=U)
        curve.params = ubar
        return curve

    # --- evaluation -----------------------------------------------------------------------

    def _prepare(self, u):
        u_arr = np.asarray(u, dtype=float)
        scalar = u_arr.ndim == 0
        flat = np.atleast_1d(u_arr).ravel()
        if not np.all(np.isfinite(flat)) or np.any((flat < 0) | (flat > 1)):
            bad = flat[~np.isfinite(flat) | (flat < 0) | (flat > 1)][0]
            raise ValueError(f"u must lie in [0, 1], got {float(bad)!r}")
        return flat, scalar, u_arr.shape

    def _derivative_points(self, k: int) -> np.ndarray:
        """Homogeneous control points of the k-th derivative curve (P&T A3.3), (dim+1, n+1-k), cached."""
        cache = self.__dict__.setdefault("_pk", [np.ascontiguousarray(self._Pw.T)])
        p, U = self.degree, self.knots
        while len(cache) <= k:
            j = len(cache)                       # build PK[j] from PK[j-1]
            prev = cache[-1]
            i = np.arange(prev.shape[1] - 1)
            den = U[i + p + 1] - U[i + j]
            with np.errstate(divide="ignore", invalid="ignore"):
                factor = np.where(den > 0, (p - j + 1) / den, 0.0)
            cache.append(factor * (prev[:, 1:] - prev[:, :-1]))
        return cache[k]

    def derivatives(self, u, order: int = 2) -> np.ndarray:
        """The curve and its derivatives up to ``order`` (<= 3 needs no more) at u.

        Parameters
        ----------
        u : float or array_like of any shape, values in [0, 1]
        order : int >= 0

        Returns
        -------
        ndarray, shape (order+1,) + u.shape + (dim,): ``out[k]`` is ``d^k C / du^k``.
        """
        order = int(order)
        if order < 0:
            raise ValueError(f"order must be >= 0, got {order}")
        flat, _, shape = self._prepare(u)
        p = self.degree
        span = _find_span(self.knots, p, self.points.shape[0] - 1, flat)
        nd = min(order, p)
        basis = _all_basis(self.knots, p, span, flat)
        Aw = np.empty((nd + 1, self.dim + 1, flat.shape[0]))
        for k in range(nd + 1):
            Aw[k] = self._weighted(basis, span, k)
        out = np.zeros((order + 1, self.dim, flat.shape[0]))
        if not self._rational:
            out[:nd + 1] = Aw[:, :-1] / self.weights[0]
        else:
            w = Aw[:, -1]
            inv_w = 1.0 / w[0]
            for k in range(nd + 1):
                v = Aw[k, :-1].copy()
                for i in range(1, k + 1):
                    v -= comb(k, i) * w[i] * out[k - i]
                out[k] = v * inv_w
            for k in range(nd + 1, order + 1):      # A^(k) = w^(k) = 0 beyond the degree
                v = np.zeros_like(out[0])
                for i in range(1, nd + 1):
                    v -= comb(k, i) * w[i] * out[k - i]
                out[k] = v * inv_w
        out = np.swapaxes(out, 1, 2)
        return out.reshape((order + 1,) + shape + (self.dim,))

    def _weighted(self, basis: np.ndarray, span: np.ndarray, k: int) -> np.ndarray:
        """The k-th derivative of the weighted curve, A^(k)(u) (dim+1, M), from the basis."""
        # A^(k)(u) = Σ_j N_{span-p+k+j, p-k}(u) PK[k]_{span-p+j}  (P&T A3.4)
        p, first = self.degree, span - self.degree
        PK = self._derivative_points(k)          # (dim+1, n+1-k), rows contiguous
        acc = basis[0, p - k] * PK.take(first, axis=1)
        for j in range(1, p - k + 1):
            acc += basis[j, p - k] * PK.take(first + j, axis=1)
        return acc

    def evaluate(self, u, order: int = 0) -> np.ndarray:
        """The ``order``-th derivative ``d^k C / du^k`` at u (order 0: the points).

        Parameters
        ----------
        u : float or array_like (N,), values in [0, 1]
        order : int, 0..3 (higher orders work too)

        Returns
        -------
        ndarray, shape (dim,) for scalar u, else (N, dim)
        """
        order = int(order)
        if self._rational or not 0 <= order <= self.degree:
            return self.derivatives(u, order)[order]
        # a B-spline's k-th derivative alone: the basis up to degree p - k, no lower orders
        flat, _, shape = self._prepare(u)
        span = _find_span(self.knots, self.degree, self.points.shape[0] - 1, flat)
        basis = _all_basis(self.knots, self.degree, span, flat, self.degree - order)
        out = self._weighted(basis, span, order)[:-1] / self.weights[0]
        return out.T.reshape(shape + (self.dim,))

    def __call__(self, u) -> np.ndarray:
        return self.evaluate(u)

    def curvature(self, u) -> np.ndarray:
        """Curvature κ = |C' × C''| / |C'|³ (Formula 66) in 1/unit, for any dimension.

        Uses ``|C'|² |C''|² - (C'·C'')²`` for ``|C' × C''|²``. Shape: like u. Where C' = 0
        (a degenerate, cusp-like parameter) the curvature is reported as inf.
        """
        d = self.derivatives(u, 2)
        d1, d2 = d[1], d[2]
        n1 = np.einsum("...i,...i->...", d1, d1)
        n2 = np.einsum("...i,...i->...", d2, d2)
        dot = np.einsum("...i,...i->...", d1, d2)
        cross = np.sqrt(np.maximum(n1 * n2 - dot * dot, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            kappa = cross / n1 ** 1.5
        return np.where(n1 > 0, kappa, np.inf)

    def speed(self, u) -> np.ndarray:
        """``|dC/du|`` at u (the arc-length integrand), shape like u [unit per unit u]."""
        return row_norm(self.evaluate(u, 1))

    # --- arc length -----------------------------------------------------------------------

    @cached_property
    def arc_table(self):
        """The fast arc-length table (built once, on first use): see :class:`ArcLengthTable`."""
        from controller.motion.arclength import ArcLengthTable
        return ArcLengthTable(self)

    @property
    def total_length(self) -> float:
        """Arc length of the whole curve [unit], from the table."""
        return self.arc_table.total

    def length(self, u0: float = 0.0, u1: float = 1.0, method: str = "table",
               tol: float = 1e-12) -> float:
        """Arc length from u0 to u1 (negative if u1 < u0) [unit].

        ``method="table"`` uses the Gauss-Legendre table (accurate to ~1e-14 relative);
        ``method="simpson"`` runs adaptive Simpson (Formulas 15-17) to absolute tolerance
        ``tol`` [unit] from scratch (slow; kept as the paper's method and a cross-check).
        """
        if method == "table":
            s = self.arc_table.arc_length(np.array([u0, u1], dtype=float))
            return float(s[1] - s[0])
        if method == "simpson":
            from controller.motion.arclength import adaptive_simpson_length
            return adaptive_simpson_length(self, u0, u1, tol)
        raise ValueError(f"method must be 'table' or 'simpson', got {method!r}")

    def arc_length(self, u) -> np.ndarray:
        """Arc length s(u) from u = 0 [unit], vectorised, shape like u."""
        return self.arc_table.arc_length(u)

    def param_at_length(self, s) -> np.ndarray:
        """The inverse map u(s): parameter at arc length s in [0, total_length], shape like s.

        Accurate to ~1e-13 of the total length in s, so sampled feeds match the commanded speed.
        """
        return self.arc_table.param_at_length(s)

    def __repr__(self) -> str:
        kind = "rational" if self._rational else "non-rational"
        return (f"NurbsCurve({self.points.shape[0]} points, dim={self.dim}, degree={self.degree}, "
                f"{kind})")


def _find_span(knots: np.ndarray, p: int, n: int, u: np.ndarray) -> np.ndarray:
    """Knot span index i with ``knots[i] <= u < knots[i+1]`` (u = 1 lands in the last span)."""
    span = np.searchsorted(knots, u, side="right") - 1
    return np.clip(span, p, n)
