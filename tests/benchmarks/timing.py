"""Timing shared by the benchmark scripts (each run as ``python tests/benchmarks/bench_*.py``)."""

from __future__ import annotations

import os
import time
from pathlib import Path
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


def cpu_per_call_us(fn: Callable[[], Any], calls: int, pause: float = 0.0, spin: bool = False) -> float:
    """Mean CPU of the calling thread per call of ``fn`` [µs], each call after ``pause`` seconds
    slept (or spun, ``spin=True``): with a pause, what a periodic task pays per period for the
    same work, caches and all."""
    cpu = 0.0
    for _ in range(calls):
        if pause and spin:
            end = time.perf_counter() + pause
            while time.perf_counter() < end:
                pass
        elif pause:
            time.sleep(pause)
        c0 = time.thread_time()
        fn()
        cpu += time.thread_time() - c0
    return 1e6 * cpu / calls


def stolen_seconds() -> float:
    """CPU time the hypervisor gave to others while this machine's CPUs wanted it (``steal`` in
    /proc/stat, all CPUs; 0 on bare metal): while the cyclic task is stolen from, no priority in
    here can help it."""
    try:
        fields = Path("/proc/stat").read_text().splitlines()[0].split()
        return int(fields[8]) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


class HostShare:
    """What the host took from a run, measured from construction to :meth:`figures`: the steal
    over it (:func:`stolen_seconds`) and the load average at its end; printed beside every
    figure, since on a shared host they say how far the figures can be trusted."""

    def __init__(self):
        self._stolen, self._start = stolen_seconds(), time.monotonic()

    def figures(self) -> dict:
        elapsed = max(time.monotonic() - self._start, 1e-9)
        return {"stolen_by_the_host_pct": round(100 * (stolen_seconds() - self._stolen) / elapsed, 2),
                "load_average_1_5_15_min": [round(x, 2) for x in os.getloadavg()]}
