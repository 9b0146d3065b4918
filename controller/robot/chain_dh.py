"""Standard DH rows of a serial 6R chain given by its joint axes: the bridge from a URDF.

A URDF places each joint by an arbitrary transform and axis; a robot file (and the closed
forms) speak standard DH. Six joint lines (a point and a positive direction each, taken at one
configuration) and the flange frame determine DH rows up to the sign of each common normal,
which is taken from the child link's own x axis when it is not perpendicular to it (so that a
URDF this package exported comes back with the DH numbers it was written from), else pointing
from one axis to the next (``a >= 0``, the textbook rule).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

_EPS = 1e-9


@dataclass(frozen=True)
class ChainDH:
    """The DH form of a chain.

    Attributes
    ----------
    dh : ndarray, shape (6, 4)
        ``a [m], alpha [rad], d [m], offset [rad]`` with ``theta = q + offset``.
    root2base : ndarray, shape (4, 4)
        DH frame 0 (z along joint 1, origin on it) in the chain's root frame.
    frames : ndarray, shape (7, 4, 4)
        DH frames 0..6 in the root frame at the configuration the lines were taken at.
    flange_residual : ndarray, shape (4, 4)
        The given flange frame in DH frame 6 (the identity when the flange's z axis is joint
        6's axis and its origin lies on it).
    """

    dh: np.ndarray
    root2base: np.ndarray
    frames: np.ndarray
    flange_residual: np.ndarray


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _perpendicular(v: np.ndarray, z: np.ndarray) -> np.ndarray | None:
    w = v - (v @ z) * z
    n = np.linalg.norm(w)
    return None if n < 1e-6 else w / n


def _signed(n: np.ndarray, hint: np.ndarray | None, fallback: np.ndarray | None) -> np.ndarray:
    """``n`` or ``-n``: agreeing with ``hint`` where it says, else with ``fallback``."""
    for ref in (hint, fallback):
        if ref is not None and abs(ref @ n) > 1e-6:
            return n if ref @ n > 0 else -n
    return n


def chain_to_dh(axes: np.ndarray, points: np.ndarray, q: np.ndarray, flange: np.ndarray,
                x_hints: np.ndarray | None = None, origin_hints: np.ndarray | None = None) -> ChainDH:
    """DH rows of six joint lines.

    Parameters
    ----------
    axes, points : ndarray, shape (6, 3)
        Each joint's positive rotation direction (unit) and a point on its axis, in the root
        frame [m], at joint values ``q``.
    q : ndarray, shape (6,)
        The joint values [rad] the lines were taken at (the DH offsets subtract them).
    flange : ndarray, shape (4, 4)
        The flange frame in the root frame at ``q``.
    x_hints, origin_hints : ndarray, shape (6, 3), optional
        Each joint's child link frame x axis and origin (root frame, at ``q``). DH frame ``i``
        takes the sign of its x axis from joint ``i``'s child link (1-based), and between
        parallel axes sits where joint ``i + 1``'s child link has its origin.

    Returns
    -------
    ChainDH
    """
    z = [_unit(np.asarray(u, dtype=float)) for u in axes]
    p = np.asarray(points, dtype=float)
    hint = (lambda i: None) if x_hints is None else (lambda i: np.asarray(x_hints[i - 1], dtype=float))
    ohint = (lambda i: None) if origin_hints is None else (lambda i: np.asarray(origin_hints[i], dtype=float))
    o = [p[0] - (p[0] @ z[0]) * z[0]]                     # foot of the root origin on joint 1
    x = [_perpendicular(np.array([1.0, 0.0, 0.0]), z[0])]
    if x[0] is None:
        x[0] = _perpendicular(np.array([0.0, 1.0, 0.0]), z[0])
    for i in range(1, 6):
        n = np.cross(z[i - 1], z[i])
        if np.linalg.norm(n) > 1e-6:                  # skew or intersecting
            w = p[i] - o[i - 1]
            b = z[i - 1] @ z[i]
            denom = 1.0 - b * b
            s = (w @ z[i - 1] - b * (w @ z[i])) / denom   # along line i-1
            t = (b * (w @ z[i - 1]) - w @ z[i]) / denom   # along line i
            foot_prev, oi = o[i - 1] + s * z[i - 1], p[i] + t * z[i]
            gap = oi - foot_prev
            xi = _signed(_unit(n), hint(i), gap if np.linalg.norm(gap) > _EPS else None)
        else:                                         # parallel (or the same line)
            anchor = o[i - 1] if ohint(i) is None else ohint(i)
            oi = p[i] + ((anchor - p[i]) @ z[i]) * z[i]
            v = _perpendicular(oi - o[i - 1], z[i - 1])
            if v is not None:
                xi = _signed(v, hint(i), v)
            else:
                xi = x[i - 1] if hint(i) is None or _perpendicular(hint(i), z[i]) is None \
                    else _perpendicular(hint(i), z[i])
        o.append(oi)
        x.append(xi)
    # Frame 6 on joint 6's axis: the flange origin's foot, z the flange's when that is along the
    # axis either way (alpha6 = 0 or 180 deg), x from the flange's x (or frame 5's).
    fz = np.asarray(flange[:3, 2], dtype=float)
    z6 = fz if np.linalg.norm(np.cross(fz, z[5])) < 1e-9 else z[5]
    f0 = np.asarray(flange[:3, 3], dtype=float)
    o.append(p[5] + ((f0 - p[5]) @ z[5]) * z[5])
    fx = _perpendicular(np.asarray(flange[:3, 0], dtype=float), z[5])
    x.append(x[5] if fx is None else fx)
    frames = np.zeros((7, 4, 4))
    rows = np.zeros((6, 4))
    for i in range(7):
        zi = z[i] if i < 6 else z6
        frames[i, :3, 0], frames[i, :3, 2], frames[i, :3, 3] = x[i], zi, o[i]
        frames[i, :3, 1] = np.cross(zi, x[i])
        frames[i, 3, 3] = 1.0
    for k in range(6):
        zk, zn = frames[k, :3, 2], frames[k + 1, :3, 2]
        xk, xn = frames[k, :3, 0], frames[k + 1, :3, 0]
        step = o[k + 1] - o[k]
        theta = math.atan2(np.cross(xk, xn) @ zk, xk @ xn)
        alpha = math.atan2(np.cross(zk, zn) @ xn, zk @ zn)
        rows[k] = [step @ xn, alpha, step @ zk, _wrap(theta - q[k])]
    return ChainDH(dh=rows, root2base=frames[0].copy(), frames=frames,
                   flange_residual=np.linalg.inv(frames[6]) @ np.asarray(flange, dtype=float))


def _wrap(angle: float) -> float:
    """``angle`` in (-pi, pi], with rounding noise at the edge snapped to +pi."""
    a = math.remainder(angle, 2 * math.pi)
    return math.pi if a <= -math.pi + 1e-12 else a
