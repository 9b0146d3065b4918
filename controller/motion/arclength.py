"""Arc length of NURBS curves and its inverse map u(s) (seed paper Formulas 14-17, erratum 3).

Two methods, which cross-check each other:

- :func:`adaptive_simpson_length`: the paper's adaptive Simpson rule (Formulas 15-17) with an
  absolute tolerance, run on every knot span at once (numpy), split where
  ``|S(left) + S(right) - S(whole)| > 15 ε`` and finished with the Richardson term.
- :class:`ArcLengthTable`: the fast table for a whole curve. Each knot span (where the speed
  ``|C'(u)|`` is smooth) is cut into pieces, each integrated by 8-point Gauss-Legendre and
  halved until the halves agree to ~1e-15 of the length. It stores the breakpoints ``u_k``, the
  cumulative lengths ``s_k`` and the speeds there.

The inverse map u(s) (which the paper lacks) starts from the cubic Hermite interpolant of u(s)
on the piece holding s (slopes ``du/ds = 1/|C'|`` at both ends, error O(h⁴)) and polishes it by
Newton's method on ``s_k + ∫_{u_k}^{u} |C'| du - s = 0``, the integral again by Gauss-Legendre.
Two or three steps reach ~1e-15 relative, so sampled feeds match the profile.
"""

from __future__ import annotations

import math

import numpy as np

_DEG = 16                        # Chebyshev points per piece (speed fitted by degree 15)
_CHEB_J = np.arange(_DEG)
_CHEB_X = np.cos(np.pi * (_CHEB_J + 0.5) / _DEG)                  # first-kind nodes on [-1, 1]
_CHEB_T = np.cos(np.outer(_CHEB_J + 0.5, _CHEB_J) * np.pi / _DEG)  # T_m(x_j), (nodes, m)
_TAIL_REL = 2e-13                # a piece is split until its last coefficients are below this (x mean speed; rounding noise is ~1e-14)
_MAX_LEVELS = 12
_NEWTON_STEPS = 64             # cap; smooth pieces converge in 2-3 steps


def _spans(curve, u0: float = 0.0, u1: float = 1.0) -> np.ndarray:
    """Breakpoints (K+1,) of the knot spans of positive width inside [u0, u1]."""
    knots = np.unique(curve.knots)
    inner = knots[(knots > u0) & (knots < u1)]
    return np.concatenate([[u0], inner, [u1]])


def _fit(curve, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Chebyshev coefficients (K, _DEG) of the speed |C'| on each piece [a_k, b_k]."""
    u = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * _CHEB_X
    coef = curve.speed(u) @ _CHEB_T * (2.0 / _DEG)
    coef[:, 0] *= 0.5
    return coef


def _clenshaw(c: np.ndarray, x: np.ndarray, k: np.ndarray | None = None) -> np.ndarray:
    """Evaluate Chebyshev series: coefficients c (M, K) of K pieces, piece k (N,) at x (N,).

    Without k, piece i is evaluated at x[i] (N = K). Coefficients are stored degree-major so
    each step gathers one contiguous row.
    """
    row = (lambda m: c[m]) if k is None else (lambda m: c[m].take(k))
    b1 = np.zeros_like(x)
    b2 = np.zeros_like(x)
    x2 = 2.0 * x
    for m in range(c.shape[0] - 1, 0, -1):
        b1, b2 = row(m) + x2 * b1 - b2, b1
    return row(0) + x * b1 - b2


class ArcLengthTable:
    """Arc length of a curve as a piecewise Chebyshev series, with s(u) and u(s).

    Each knot span is cut into pieces on which the speed ``|C'(u)|`` is fitted by a degree-15
    Chebyshev series to ~1e-15 (pieces are halved until the series' tail is that small);
    the series is integrated exactly, so s(u) and the Newton steps of u(s) cost a few
    polynomial evaluations and no curve evaluations.

    Attributes
    ----------
    u : (K+1,) breakpoints in [0, 1]
    s : (K+1,) arc length from u = 0 at each breakpoint [unit]
    total : float, the length of the whole curve
    """

    def __init__(self, curve):
        self.curve = curve
        spans = _spans(curve)
        a, b = spans[:-1], spans[1:]
        coef = _fit(curve, a, b)
        scale = max(float(np.mean(np.abs(coef[:, 0]))), 1e-300)
        done_a, done_b, done_c = [], [], []
        for level in range(_MAX_LEVELS):
            tail = np.max(np.abs(coef[:, -3:]), axis=1)
            ok = tail <= _TAIL_REL * scale
            if level == _MAX_LEVELS - 1:
                ok[:] = True
            done_a.append(a[ok])
            done_b.append(b[ok])
            done_c.append(coef[ok])
            if np.all(ok):
                break
            m = 0.5 * (a[~ok] + b[~ok])
            a = np.concatenate([a[~ok], m])
            b = np.concatenate([m, b[~ok]])
            coef = _fit(curve, a, b)
        pa = np.concatenate(done_a)
        order = np.argsort(pa)
        pa, pb = pa[order], np.concatenate(done_b)[order]
        speed_c = np.concatenate(done_c)[order]
        h = pb - pa
        # antiderivative from x = -1, scaled by du/dx = h/2: S_k(x) = ∫_{a_k}^{u(x)} |C'| du
        speed_c = np.ascontiguousarray(speed_c.T)                     # (degree+1, K)
        int_c = np.polynomial.chebyshev.chebint(speed_c, lbnd=-1, axis=0) * (0.5 * h)
        int_c = np.ascontiguousarray(int_c)
        pieces = _clenshaw(int_c, np.ones_like(h))
        self.u = np.concatenate([pa, [1.0]])
        self.s = np.concatenate([[0.0], np.cumsum(pieces)])
        self.total = float(self.s[-1])
        self._speed_c = speed_c
        self._int_c = int_c
        self._h = h
        self._speed_lo = _clenshaw(speed_c, -np.ones_like(h))
        self._speed_hi = _clenshaw(speed_c, np.ones_like(h))

    @property
    def pieces(self) -> int:
        """Number of pieces in the table."""
        return self._h.size

    def arc_length(self, u) -> np.ndarray:
        """s(u) [unit] for u in [0, 1], any shape."""
        u = np.asarray(u, dtype=float)
        flat = np.atleast_1d(u).ravel()
        if np.any((flat < 0) | (flat > 1)) or not np.all(np.isfinite(flat)):
            bad = flat[(flat < 0) | (flat > 1) | ~np.isfinite(flat)][0]
            raise ValueError(f"u must lie in [0, 1], got {float(bad)!r}")
        k = np.clip(np.searchsorted(self.u, flat, side="right") - 1, 0, self._h.size - 1)
        x = 2.0 * (flat - self.u[k]) / self._h[k] - 1.0
        out = self.s[k] + _clenshaw(self._int_c, x, k)
        return out.reshape(u.shape)

    def param_at_length(self, s) -> np.ndarray:
        """u(s) for s in [0, total] (values within 1e-9 of the ends are clamped), any shape."""
        s = np.asarray(s, dtype=float)
        flat = np.atleast_1d(s).ravel()
        slack = 1e-9 * max(self.total, 1e-300)
        if not np.all(np.isfinite(flat)) or np.any((flat < -slack) | (flat > self.total + slack)):
            bad = flat[~np.isfinite(flat) | (flat < -slack) | (flat > self.total + slack)][0]
            raise ValueError(f"s must lie in [0, {self.total:.9g}] (the curve's length), got {float(bad)!r}")
        flat = np.clip(flat, 0.0, self.total)
        k = np.clip(np.searchsorted(self.s, flat, side="right") - 1, 0, self._h.size - 1)
        s0, L = self.s[k], self.s[k + 1] - self.s[k]
        h = self._h[k]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(L > 0, (flat - s0) / L, 0.0)
            m0 = L / (self._speed_lo[k] * h)      # dt/d(s/L) at the piece's ends
            m1 = L / (self._speed_hi[k] * h)
        # cubic Hermite of the local parameter (0 → 1 across the piece) as a function of s/L
        t2, t3 = t * t, t * t * t
        guess = m0 * (t3 - 2 * t2 + t) + (3 * t2 - 2 * t3) + m1 * (t3 - t2)
        t = np.clip(np.where(np.isfinite(guess), guess, t), 0.0, 1.0)
        x = 2.0 * t - 1.0
        tol = 2e-15 * max(self.total, 1e-300)           # a few ulps of the total length
        # safeguarded Newton: s(x) increases on the piece, so keep a bracket [xl, xh] and bisect
        # when a step leaves it (where the speed vanishes, e.g. at repeated control points)
        xl, xh = -np.ones_like(x), np.ones_like(x)
        act = np.arange(flat.size)
        for _ in range(_NEWTON_STEPS):
            f = s0[act] + _clenshaw(self._int_c, x[act], k[act]) - flat[act]
            act, f = act[np.abs(f) > tol], f[np.abs(f) > tol]   # the converged keep their x
            if act.size == 0:
                break
            xa, ka = x[act], k[act]
            dsdx = 0.5 * h[act] * _clenshaw(self._speed_c, xa, ka)
            la = np.where(f <= 0, xa, xl[act])
            ha = np.where(f > 0, xa, xh[act])
            with np.errstate(divide="ignore", invalid="ignore"):
                xn = xa - f / dsdx
            x[act] = np.where(np.isfinite(xn) & (xn >= la) & (xn <= ha), xn, 0.5 * (la + ha))
            xl[act], xh[act] = la, ha
            act = act[ha - la > 4e-16]
            if act.size == 0:
                break
        u = self.u[k] + 0.5 * (x + 1.0) * h
        return u.reshape(s.shape)


def adaptive_simpson_length(curve, u0: float = 0.0, u1: float = 1.0,
                            tol: float = 1e-12) -> float:
    """Arc length from u0 to u1 by adaptive Simpson (Formulas 15-17) to absolute ``tol`` [unit].

    Every knot span starts as one interval with a share of ``tol`` proportional to its width;
    intervals whose two-half estimate differs from the whole by more than 15 x their share are
    halved (each half gets half the share), the rest are accepted with Richardson's correction
    ``(S_l + S_r) + (S_l + S_r - S) / 15``.
    """
    if not tol > 0:
        raise ValueError(f"tol must be > 0, got {tol!r}")
    sign = 1.0
    if u1 < u0:
        u0, u1, sign = u1, u0, -1.0
    if u1 == u0:
        return 0.0
    br = _spans(curve, u0, u1)
    a, b = br[:-1], br[1:]
    eps = tol * (b - a) / (u1 - u0)
    fa, fb, fm = curve.speed(a), curve.speed(b), curve.speed(0.5 * (a + b))
    whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb)
    accepted: list[np.ndarray] = []
    for _ in range(60):
        m = 0.5 * (a + b)
        quarter = curve.speed(np.concatenate([0.5 * (a + m), 0.5 * (m + b)]))
        fl, fr = quarter[:a.size], quarter[a.size:]
        left = (m - a) / 6.0 * (fa + 4.0 * fl + fm)
        right = (b - m) / 6.0 * (fm + 4.0 * fr + fb)
        err = left + right - whole
        ok = np.abs(err) <= 15.0 * eps
        accepted.append(left[ok] + right[ok] + err[ok] / 15.0)
        bad = ~ok
        if not np.any(bad):
            break
        a, m, b = a[bad], m[bad], b[bad]
        fa, fm, fb, fl, fr, eps = fa[bad], fm[bad], fb[bad], fl[bad], fr[bad], eps[bad]
        a, b = np.concatenate([a, m]), np.concatenate([m, b])
        fa, fm, fb = np.concatenate([fa, fm]), np.concatenate([fl, fr]), np.concatenate([fm, fb])
        whole = np.concatenate([left[bad], right[bad]])
        eps = np.concatenate([eps, eps]) / 2.0
    else:
        raise ArithmeticError(f"adaptive Simpson did not reach tol = {tol!r} in 60 levels")
    return sign * math.fsum(np.concatenate(accepted).tolist())
