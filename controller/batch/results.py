"""What one job of a batch gave: the outcome and the figures of its run (JSON on disk).

Units are the ones people read (mm, degrees, %, s) because results are for reports, caches and
baselines, which people open. ``outcome`` is the verdict:

- ``done``: the program ended, no fault alarm;
- ``failed``: the run said no: a program error (``where`` is its ``file:line:col``), a fault,
  an emergency stop, or still waiting at the run's controller-time ``--timeout``;
- ``timeout``: the job did not end within its wall-clock time limit and was ended;
- ``error``: the batch could not run it (its worker died again and again, an internal error).

``done`` and ``failed`` are facts of the program and the options (deterministic, cached);
``timeout`` and ``error`` are facts of the machine, never cached.
"""

from __future__ import annotations

import json
import re
from dataclasses import asdict, dataclass, field, fields

OUTCOMES = ("done", "failed", "timeout", "error")
#: The outcomes that depend only on the job (kept in the cache).
DETERMINISTIC = ("done", "failed")
#: ``file.prg:line:col`` in a message (the first one: where the error is).
WHERE_RE = re.compile(r"(?P<where>[^\s:]+\.prg:\d+(?::\d+)?)")
#: Fields that describe how a job was run, not what it gave (left out of comparisons).
RUN_FACTS = ("wall_time", "worker", "cached")


@dataclass
class JobResult:
    """One job's result; see the module docstring for ``outcome``.

    ``instructions`` lists ``{"file", "line", "seconds", "runs"}`` per instruction the run spent
    time on (``file`` the program file the line is in: a CALLed program's own, in the folder as
    named); ``torque_share`` (6,) is each joint's peak planned torque as % of its peak torque;
    ``following_error`` (6,) the max following error per axis [deg]; ``alarms`` the alarms of
    the run (``code``, ``axis``, ``time`` s, ``severity``, ``text``); ``bus_log_sha256`` the
    sha256 of the run's candump bus log, its lines in time order
    (:func:`controller.batch.adapter.bus_log_digest`: the same run gives the same digest).
    """

    job: str
    program: str
    variant: dict
    outcome: str
    key: str = ""
    result: str = ""                  # the run's own: done, fault, estop, stopped, timeout, error
    message: str | None = None
    where: str | None = None          # file:line:col of a program error
    cycle_time: float | None = None   # s
    cycles: int = 0
    instructions: list = field(default_factory=list)
    max_deviation: float | None = None   # mm
    end_error: float | None = None       # mm
    torque_share: list = field(default_factory=list)      # % per joint
    following_error: list = field(default_factory=list)   # deg per axis
    alarms: list = field(default_factory=list)
    holding_torque: str | None = None     # N m per joint once the arm stands, as controller run prints
    bus_log_sha256: str | None = None
    wall_time: float = 0.0
    worker: str | None = None
    cached: bool = False

    def __post_init__(self) -> None:
        if self.outcome not in OUTCOMES:
            raise ValueError(f"outcome must be one of {OUTCOMES}, got {self.outcome!r}")
        if self.where is None and self.message:
            m = WHERE_RE.search(self.message)
            if m is not None and self.result == "error":
                self.where = m.group("where")

    @property
    def passed(self) -> bool:
        return self.outcome == "done"

    @property
    def headline(self) -> str:
        """One line: why the job did not pass (empty when it did)."""
        if self.passed:
            return ""
        lines = (self.message or self.result or self.outcome).strip().splitlines() or [self.outcome]
        text = next((ln for ln in lines if self.where and ln.startswith(self.where)), lines[0]).strip()
        if self.where and self.where not in text:
            text = f"{self.where}: {text}"
        return text

    def facts(self) -> dict:
        """The deterministic part: everything but how it was run (for comparisons)."""
        d = asdict(self)
        for name in RUN_FACTS:
            d.pop(name)
        return d

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "JobResult":
        if not isinstance(data, dict):
            raise ValueError("a job result is a JSON object")
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})


def dump_results(results: list[JobResult]) -> str:
    """The results of a batch as JSON text (the ``results.json`` a baseline is)."""
    return json.dumps({"format": "robot-cell batch results 1", "jobs": [r.to_dict() for r in results]},
                      indent=1, sort_keys=True) + "\n"


def load_results(text: str, source: str) -> list[JobResult]:
    """Results from :func:`dump_results` text; errors name ``source``."""
    from controller.errors import ControllerError

    try:
        data = json.loads(text)
        jobs = data["jobs"]
        if not isinstance(jobs, list):
            raise TypeError("jobs is not a list")
        return [JobResult.from_dict(j) for j in jobs]
    except (ValueError, KeyError, TypeError) as exc:
        raise ControllerError(f"{source}: not a batch results file ({exc}); give the results.json "
                              "of an earlier batch's --report folder") from None
