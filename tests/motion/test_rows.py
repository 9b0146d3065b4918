"""The column-by-column reductions give NumPy's own values, bit for bit, on seeded arrays with
signed zeros, tiny and huge magnitudes, infinities and NaNs."""

import numpy as np
import pytest

from controller.motion.rows import row_count, row_max, row_min, row_norm, row_sum


def _arrays():
    rng = np.random.default_rng(2027)
    for shape in [(5426, 6), (333, 3), (1000, 4), (77, 8, 6), (0, 6), (50, 2), (40, 7), (30, 9),
                  (60, 8), (25, 16), (20, 17), (6,), (20, 1)]:
        a = rng.normal(size=shape) * 10.0 ** rng.integers(-150, 150, size=shape)
        if a.size > 40:
            flat = a.reshape(-1)
            flat[::11] = -0.0
            flat[5::97] = np.inf
            flat[7::89] = -np.inf
            flat[3::101] = np.nan
        yield a


@pytest.mark.parametrize("a", list(_arrays()), ids=lambda a: "x".join(map(str, a.shape)))
def test_row_reductions_are_numpys_bit_for_bit(a):
    with np.errstate(all="ignore"):
        for mine, numpys in ((row_max(a), np.max(a, axis=-1)), (row_min(a), np.min(a, axis=-1)),
                             (row_sum(a), np.sum(a, axis=-1)),
                             (row_norm(a), np.linalg.norm(a, axis=-1)),
                             (row_norm(a, keepdims=True), np.linalg.norm(a, axis=-1, keepdims=True))):
            assert mine.shape == numpys.shape
            np.testing.assert_array_equal(mine, numpys)
            assert np.array_equal(np.signbit(mine), np.signbit(numpys))


def test_row_count_is_numpys_sum_of_booleans():
    rng = np.random.default_rng(7)
    for shape in [(5426, 7), (10, 1), (30, 16), (12, 17), (7,), (0, 7), (4, 3, 5)]:
        a = rng.uniform(size=shape) > 0.4
        mine, numpys = row_count(a), np.sum(a, axis=-1)
        assert mine.dtype == numpys.dtype and np.array_equal(mine, numpys)
