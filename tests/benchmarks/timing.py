"""Timing shared by the benchmark scripts (each run as ``python tests/benchmarks/bench_*.py``)."""

from __future__ import annotations

import time
from typing import Any, Callable


def best_time_with_result(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """Smallest wall time [s] of ``repeats`` calls of ``fn``, and the last call's result.

    The minimum is the figure least disturbed by whatever else the machine is doing.
    """
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def best_time(fn: Callable[[], Any], repeats: int) -> float:
    """Smallest wall time [s] of ``repeats`` calls of ``fn``."""
    return best_time_with_result(fn, repeats)[0]
