"""The realtime clock's jitter percentiles over a sliding window (controller.bus.jitter)."""

import numpy as np
import pytest

from controller.bus.jitter import RESOLUTION, WindowedPercentiles


def lower_rank(values, q):
    v = np.sort(np.asarray(values))
    return v[int(q / 100.0 * (len(v) - 1))]


def test_percentiles_match_the_sorted_window_to_the_resolution():
    rng = np.random.default_rng(7)
    window = WindowedPercentiles(5000)
    values = rng.exponential(60e-6, 12_000)          # start jitters of tens of microseconds
    for v in values:
        window.add(float(v))
    kept = values[-5000:]                             # only the last 5000 count
    for q in (0, 50, 90, 99, 100):
        got = window.percentiles([q])[0]
        assert lower_rank(kept, q) - RESOLUTION <= got <= lower_rank(kept, q)


def test_old_values_leave_the_window():
    window = WindowedPercentiles(100)
    for _ in range(100):
        window.add(5e-3)                               # a bad second ...
    for _ in range(100):
        window.add(10e-6)                              # ... then a quiet one
    assert window.percentiles([99]) == [pytest.approx(10e-6, abs=RESOLUTION)]


def test_beyond_the_histogram_the_value_is_exact():
    window = WindowedPercentiles(10)
    for v in [1e-5] * 8 + [0.05, 0.25]:               # two stalls of 50 and 250 ms
        window.add(v)
    assert window.percentiles([100]) == [0.25]
    assert window.percentiles([0])[0] == pytest.approx(1e-5, abs=RESOLUTION)


def test_empty_window_and_bad_arguments():
    window = WindowedPercentiles(3)
    assert window.percentiles([50, 99]) == [0.0, 0.0]
    with pytest.raises(ValueError, match="between 0 and 100"):
        window.add(1e-3)
        window.percentiles([101])
    with pytest.raises(ValueError, match="size=0"):
        WindowedPercentiles(0)
