"""JUnit XML of a batch: one testcase per job, the way Jenkins, GitLab and GitHub read it.

``<testsuites>`` holds one ``<testsuite>`` per program file; each job is a ``<testcase>``
(``classname`` the program file, ``name`` the variant, ``time`` its wall time [s]). A job that
failed (a program error, a fault, a timeout in the program) has a ``<failure>`` with the one-line
reason in ``message`` (the program error's ``file:line:col`` first) and the whole message as its
text; a job the batch could not run (time limit, dead workers) has an ``<error>``. Every job's
figures go to its ``<system-out>``. Valid against the common JUnit schema (Jenkins xUnit's
``junit-10.xsd``, tested); characters XML 1.0 cannot hold are replaced.
"""

from __future__ import annotations

import re
import socket
import time
import xml.etree.ElementTree as ET
from pathlib import Path

from controller.batch.results import JobResult
from controller.batch.variants import variant_label
from controller.outputs import write_atomic

#: Characters XML 1.0 does not allow (control characters but tab, newline, carriage return).
_ILLEGAL = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")
#: Longest message attribute [characters]; the full text is the element's body.
MAX_MESSAGE = 1000


def _clean(text: str | None) -> str:
    return _ILLEGAL.sub("\ufffd", text or "")


def _seconds(value: float | None) -> str:
    return f"{max(float(value or 0.0), 0.0):.3f}"


def job_summary(r: JobResult) -> str:
    """The job's figures as lines for a person (system-out, the report)."""
    lines = [f"outcome {r.outcome} (run: {r.result or '-'}){' from the cache' if r.cached else ''}"]
    if r.cycle_time is not None:
        lines.append(f"cycle time {r.cycle_time:.3f} s ({r.cycles} cycles)")
    if r.max_deviation is not None:
        lines.append(f"path deviation {r.max_deviation:.4f} mm; end point {r.end_error or 0.0:.4f} mm")
    if r.following_error:
        lines.append("following error (deg) " + " ".join(f"J{i + 1} {v:.4f}" for i, v in enumerate(r.following_error)))
    if r.torque_share:
        lines.append("peak torque (% of peak) " + " ".join(f"J{i + 1} {v:.1f}" for i, v in enumerate(r.torque_share)))
    if r.holding_torque:
        lines.append(f"holding torque at the end (N m) {r.holding_torque}")
    for a in r.alarms:
        lines.append(f"alarm {a.get('code')} axis {a.get('axis') or '-'} t={float(a.get('time') or 0):.3f} s "
                     f"[{a.get('severity')}] {a.get('text')}")
    if r.bus_log_sha256:
        lines.append(f"bus log sha256 {r.bus_log_sha256}")
    if r.message:
        lines.append(r.message)
    return "\n".join(lines)


def junit_xml(results: list[JobResult], name: str = "controller batch") -> str:
    """The JUnit XML text of ``results``."""
    suites: dict[str, list[JobResult]] = {}
    for r in results:
        suites.setdefault(r.program, []).append(r)
    stamp = time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime())
    host = socket.gethostname()

    def counts(rs: list[JobResult]) -> dict:
        return {"tests": str(len(rs)), "failures": str(sum(r.outcome == "failed" for r in rs)),
                "errors": str(sum(r.outcome in ("timeout", "error") for r in rs)),
                "time": _seconds(sum(r.wall_time for r in rs))}

    root = ET.Element("testsuites", {"name": name, **counts(results)})
    for program, rs in suites.items():
        suite = ET.SubElement(root, "testsuite", {"name": _clean(program), **counts(rs), "skipped": "0",
                                                   "timestamp": stamp, "hostname": _clean(host)})
        for r in rs:
            case = ET.SubElement(suite, "testcase", {"classname": _clean(program),
                                                     "name": _clean(variant_label(r.variant) or "default"),
                                                     "time": _seconds(r.wall_time)})
            if not r.passed:
                tag = "failure" if r.outcome == "failed" else "error"
                element = ET.SubElement(case, tag, {"message": _clean(r.headline)[:MAX_MESSAGE],
                                                    "type": r.result or r.outcome})
                element.text = _clean(r.message or r.headline)
            ET.SubElement(case, "system-out").text = _clean(job_summary(r))
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_junit(path: str | Path, results: list[JobResult]) -> None:
    write_atomic(path, junit_xml(results))
