"""Reductions along a short last axis (a position, a quaternion, a joint vector) of many rows at
once, taken column by column.

NumPy reduces an (N, 6) array along its last axis through its buffered iterator, row by row:
for the 5,400 samples of a path planned at 1 ms that is about 300 µs for a max, against 40 µs
for five ``np.maximum`` of its columns. The planner takes several such reductions per sample
set. These give NumPy's values bit for bit: a sum adds the entries from the first to the last
(NumPy's order below eight entries), a max or a min is exact in any order, and the norm is the
square root of that sum of squares (``np.linalg.norm``'s formula). Longer axes go to NumPy
itself (its pairwise sums group differently from eight entries on).
"""

from __future__ import annotations

import numpy as np

_SHORT = 7          # longest last axis summed column by column (of arrays of rows: ndim >= 2)
_EXTREMES = 16      # longest last axis whose max or min is taken column by column (exact in any order)


def row_max(a: np.ndarray) -> np.ndarray:
    """``np.max(a, axis=-1)``: (..., K) → (...)."""
    return _extreme(np.maximum, np.max, a)


def row_min(a: np.ndarray) -> np.ndarray:
    """``np.min(a, axis=-1)``: (..., K) → (...)."""
    return _extreme(np.minimum, np.min, a)


def _extreme(pairwise, numpys, a) -> np.ndarray:
    a = np.asarray(a)
    if a.ndim < 2 or not 2 <= a.shape[-1] <= _EXTREMES:
        return numpys(a, axis=-1)
    out = pairwise(a[..., 0], a[..., 1])
    for j in range(2, a.shape[-1]):
        pairwise(out, a[..., j], out=out)
    return out


def row_sum(a: np.ndarray) -> np.ndarray:
    """``np.sum(a, axis=-1)``: (..., K) → (...)."""
    a = np.asarray(a)
    if a.ndim < 2 or not 2 <= a.shape[-1] <= _SHORT:
        return np.sum(a, axis=-1)
    out = a[..., 0] + a[..., 1]
    for j in range(2, a.shape[-1]):
        out += a[..., j]
    return out


def row_count(a: np.ndarray) -> np.ndarray:
    """``np.sum(a, axis=-1)`` of a boolean array: the True entries of each row, (..., K) → (...)
    of int."""
    a = np.asarray(a, dtype=bool)
    if a.ndim < 2 or not 1 <= a.shape[-1] <= _EXTREMES:
        return np.sum(a, axis=-1)
    out = a[..., 0].astype(np.intp)
    for j in range(1, a.shape[-1]):
        out += a[..., j]
    return out


def row_norm(a: np.ndarray, keepdims: bool = False) -> np.ndarray:
    """``np.linalg.norm(a, axis=-1, keepdims=keepdims)`` of a float array: (..., K) → (...)
    (or (..., 1))."""
    a = np.asarray(a, dtype=float)
    if a.ndim < 2 or not 2 <= a.shape[-1] <= _SHORT:
        return np.linalg.norm(a, axis=-1, keepdims=keepdims)
    out = a[..., 0] * a[..., 0]
    for j in range(1, a.shape[-1]):
        out += a[..., j] * a[..., j]
    out = np.sqrt(out)
    return out[..., None] if keepdims else out
