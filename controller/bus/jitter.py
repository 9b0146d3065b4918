"""Percentiles of the realtime clock's start jitter over a sliding window, cheap enough to ask
for between two cycles.

Sorting the window (``np.percentile`` over 32,768 samples) costs about 1 ms: asked for by the
state snapshot five times a second, inside the cyclic task, that alone made cycles late. A
window histogram of 1 µs bins answers the same question in a few tens of microseconds and costs
two array updates per cycle.
"""

from __future__ import annotations

from collections import deque

import numpy as np

#: [s] resolution of the percentiles: a value is reported as the lower edge of its bin
RESOLUTION = 1e-6
#: Bins of the window histogram (0 .. 20 ms); a percentile beyond them is taken from the
#: window itself, exactly (rare: a cycle that late has cost the drives their SYNC anyway)
BINS = 20_000


class WindowedPercentiles:
    """Percentiles over the last ``size`` values added (values in seconds, ≥ 0).

    Parameters
    ----------
    size : int
        Values kept in the window.
    """

    def __init__(self, size: int):
        if size < 1:
            raise ValueError(f"a window needs at least one value, got size={size}")
        self.size = int(size)
        self._values: deque[float] = deque(maxlen=self.size)
        self._counts = np.zeros(BINS, dtype=np.int64)

    def __len__(self) -> int:
        return len(self._values)

    @staticmethod
    def _bin(value: float) -> int:
        return min(int(value / RESOLUTION), BINS - 1) if value > 0 else 0

    def add(self, value: float) -> None:
        """One more value; the oldest leaves once the window is full."""
        if len(self._values) == self.size:
            self._counts[self._bin(self._values[0])] -= 1
        self._values.append(value)
        self._counts[self._bin(value)] += 1

    def clear(self) -> None:
        self._values.clear()
        self._counts[:] = 0

    def percentiles(self, qs) -> list[float]:
        """The ``qs`` percentiles (0..100) of the window [s], to :data:`RESOLUTION` (the value
        at rank ``q/100·(n-1)``, as ``np.percentile``'s nearest-lower rank); 0 for an empty one."""
        n = len(self._values)
        if n == 0:
            return [0.0 for _ in qs]
        cumulative = np.cumsum(self._counts)
        out = []
        for q in qs:
            if not 0.0 <= q <= 100.0:
                raise ValueError(f"a percentile is between 0 and 100, got {q}")
            rank = int(q / 100.0 * (n - 1))
            b = int(np.searchsorted(cumulative, rank, side="right"))
            if b >= BINS - 1:   # in the overflow bin: the exact value, from the window
                out.append(float(np.partition(np.fromiter(self._values, float, n), rank)[rank]))
            else:
                out.append(b * RESOLUTION)
        return out
