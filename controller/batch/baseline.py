"""A batch against a baseline (an earlier batch's ``results.json``): what got worse, by job.

Jobs are matched by name (program file and variant). A job fails the comparison when

- its cycle time is more than ``slower`` (a share: 0.05 is 5 %) above the baseline's;
- it raises an alarm the baseline's run did not (same code, axis and severity);
- it fails (or fails differently) where the baseline's run did not.

Jobs the baseline does not have are listed, never a failure (a new program has no history).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from controller.batch.jobs import read_limited
from controller.batch.results import JobResult, load_results
from controller.errors import ControllerError

#: Default share a cycle time may grow before the batch fails (5 %).
DEFAULT_SLOWER = 0.05
#: Largest baseline read [bytes] (a result is a few KiB: room for the largest batch, MAX_JOBS).
MAX_BASELINE_BYTES = 256 * 1024 * 1024


@dataclass(frozen=True)
class Regression:
    """One thing that got worse: ``kind`` is ``slower``, ``alarm`` or ``error``."""

    job: str
    kind: str
    text: str

    def __str__(self) -> str:
        return f"{self.job}: {self.text}"


@dataclass
class Comparison:
    regressions: list[Regression]
    new_jobs: list[str]
    baseline: dict[str, JobResult]

    @property
    def failed(self) -> bool:
        return bool(self.regressions)


def parse_share(text: str) -> float:
    """``5%`` or ``0.05`` → 0.05; finite, 0 to 10 (1000 %)."""
    raw = text.strip()
    try:
        value = float(raw[:-1]) / 100.0 if raw.endswith("%") else float(raw)
    except ValueError:
        raise ControllerError(f"--slower {text}: give a share such as 5% or 0.05") from None
    if not (math.isfinite(value) and 0.0 <= value <= 10.0):
        raise ControllerError(f"--slower {text}: give 0% to 1000%")
    return value


def load_baseline(path: str | Path) -> list[JobResult]:
    path = Path(path)
    data = read_limited(path, "baseline", MAX_BASELINE_BYTES)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ControllerError(f"{path}: the baseline is not UTF-8 text; give an earlier batch's "
                              "results.json") from None
    return load_results(text, str(path))


def _alarm_key(alarm: dict) -> tuple:
    return (str(alarm.get("code")), alarm.get("axis"), str(alarm.get("severity")))


def compare(results: list[JobResult], baseline: list[JobResult], slower: float = DEFAULT_SLOWER) -> Comparison:
    """What in ``results`` got worse against ``baseline`` (see the module docstring)."""
    before = {r.job: r for r in baseline}
    regressions: list[Regression] = []
    new_jobs: list[str] = []
    for r in results:
        b = before.get(r.job)
        if b is None:
            new_jobs.append(r.job)
            continue
        if not r.passed and (b.passed or b.headline != r.headline):
            regressions.append(Regression(r.job, "error", f"new error: {r.headline}"
                                          + ("" if b.passed else f" (the baseline's: {b.headline})")))
        if r.cycle_time is not None and b.cycle_time is not None and b.cycle_time > 0:
            share = r.cycle_time / b.cycle_time - 1.0
            if share > slower:
                regressions.append(Regression(
                    r.job, "slower", f"cycle time {r.cycle_time:.3f} s is {100 * share:.1f} % slower than the "
                    f"baseline's {b.cycle_time:.3f} s (more than {100 * slower:g} %)"))
        known = {_alarm_key(a) for a in b.alarms}
        for a in r.alarms:
            if _alarm_key(a) not in known:
                known.add(_alarm_key(a))
                regressions.append(Regression(r.job, "alarm", f"new alarm {a.get('code')} axis "
                                              f"{a.get('axis') or '-'} [{a.get('severity')}]: {a.get('text')}"))
    return Comparison(regressions, new_jobs, before)
