"""The report folder of a batch: ``results.json``, ``summary.md``, ``summary.html``, a plot.

``results.json`` is every job's result (what ``--baseline`` reads next time);
``summary.md`` and ``summary.html`` the same table for people (a CI job's artifact, GitLab and
GitHub render the Markdown); ``cycle_times.png`` the cycle time of each job as a bar, the
baseline's as a mark on it. Every file is written atomically; text from programs is escaped.
"""

from __future__ import annotations

import html
import io
from pathlib import Path

from controller.batch.baseline import Comparison
from controller.batch.results import JobResult, dump_results
from controller.outputs import check_writable, write_atomic

#: Most jobs the plot shows (those whose cycle time changed most, then the slowest).
MAX_PLOTTED = 300


def _rows(results: list[JobResult], comparison: Comparison | None) -> list[list[str]]:
    base = comparison.baseline if comparison is not None else {}
    worse = {}
    for reg in comparison.regressions if comparison is not None else []:
        worse.setdefault(reg.job, []).append(reg.text)
    rows = []
    for r in results:
        b = base.get(r.job)
        ct = f"{r.cycle_time:.3f}" if r.cycle_time is not None else "-"
        bt = f"{b.cycle_time:.3f}" if b is not None and b.cycle_time is not None else "-"
        change = (f"{100 * (r.cycle_time / b.cycle_time - 1):+.1f} %"
                  if b is not None and r.cycle_time is not None and b.cycle_time else "-")
        notes = worse.get(r.job, []) + ([r.headline] if r.headline else [])
        rows.append([r.job, r.outcome + (" (cached)" if r.cached else ""), ct, bt, change,
                     f"{r.max_deviation:.4f}" if r.max_deviation is not None else "-",
                     f"{max(r.torque_share):.1f}" if r.torque_share else "-", str(len(r.alarms)),
                     "; ".join(dict.fromkeys(notes))])
    return rows


HEADER = ["job", "outcome", "cycle time [s]", "baseline [s]", "change", "path deviation [mm]",
          "peak torque [%]", "alarms", "notes"]


def _headline(results: list[JobResult], comparison: Comparison | None) -> str:
    failed = sum(not r.passed for r in results)
    cached = sum(r.cached for r in results)
    text = f"{len(results)} jobs: {len(results) - failed} passed, {failed} failed, {cached} from the cache"
    if comparison is not None:
        text += (f"; against the baseline: {len(comparison.regressions)} regressions"
                 + (f", {len(comparison.new_jobs)} new jobs" if comparison.new_jobs else ""))
    return text


def markdown(results: list[JobResult], comparison: Comparison | None) -> str:
    def cell(text: str) -> str:
        return text.replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ")

    out = ["# controller batch", "", _headline(results, comparison), ""]
    if comparison is not None and comparison.regressions:
        out += ["## Regressions", ""] + [f"- {cell(str(reg))}" for reg in comparison.regressions] + [""]
    out += ["## Jobs", "", "| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    out += ["| " + " | ".join(cell(c) for c in row) + " |" for row in _rows(results, comparison)]
    out += ["", "![cycle time per job](cycle_times.png)", ""]
    return "\n".join(out)


def html_page(results: list[JobResult], comparison: Comparison | None) -> str:
    e = html.escape
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8"><title>controller batch</title>',
             "<style>body{font-family:sans-serif}table{border-collapse:collapse}td,th{border:1px solid #bbb;"
             "padding:2px 6px;text-align:left}.failed,.error,.timeout{background:#fdd}</style></head><body>",
             "<h1>controller batch</h1>", f"<p>{e(_headline(results, comparison))}</p>"]
    if comparison is not None and comparison.regressions:
        parts += ["<h2>Regressions</h2><ul>"] + [f"<li>{e(str(reg))}</li>" for reg in comparison.regressions] + ["</ul>"]
    parts += ["<h2>Jobs</h2><table><tr>" + "".join(f"<th>{e(h)}</th>" for h in HEADER) + "</tr>"]
    for r, row in zip(results, _rows(results, comparison)):
        parts.append(f'<tr class="{e(r.outcome)}">' + "".join(f"<td>{e(c)}</td>" for c in row) + "</tr>")
    parts += ["</table>", '<p><img src="cycle_times.png" alt="cycle time per job"></p>', "</body></html>", ""]
    return "\n".join(parts)


def plot_png(results: list[JobResult], comparison: Comparison | None) -> bytes:
    """A bar per job (its cycle time [s]) with the baseline's as a black mark."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    base = comparison.baseline if comparison is not None else {}
    timed = [r for r in results if r.cycle_time is not None]

    def change(r: JobResult) -> float:
        b = base.get(r.job)
        return abs(r.cycle_time - b.cycle_time) if b is not None and b.cycle_time is not None else 0.0

    shown = sorted(timed, key=lambda r: (-change(r), -r.cycle_time))[:MAX_PLOTTED]
    shown = [r for r in timed if r in shown]
    fig = Figure(figsize=(9, 1.2 + 0.28 * max(len(shown), 1)))
    ax = fig.add_subplot()
    y = range(len(shown))
    ax.barh(list(y), [r.cycle_time for r in shown], color=["tab:blue" if r.passed else "tab:red" for r in shown],
            label="this batch")
    marks = [(i, base[r.job].cycle_time) for i, r in enumerate(shown)
             if r.job in base and base[r.job].cycle_time is not None]
    if marks:
        ax.plot([m[1] for m in marks], [m[0] for m in marks], "k|", markersize=14, mew=2, label="baseline")
    ax.set_yticks(list(y), [r.job for r in shown], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("cycle time [s]")
    title = "cycle time per job" + (f" ({len(shown)} of {len(timed)}: the largest changes)"
                                    if len(shown) < len(timed) else "")
    ax.set_title(title)
    if shown:
        ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return buf.getvalue()


def write_report(folder: str | Path, results: list[JobResult], comparison: Comparison | None = None) -> Path:
    """Write the report folder (created if need be); returns it."""
    folder = check_writable(folder, "--report", folder=True)
    write_atomic(folder / "results.json", dump_results(results))
    write_atomic(folder / "summary.md", markdown(results, comparison))
    write_atomic(folder / "summary.html", html_page(results, comparison))
    png = plot_png(results, comparison)
    tmp = folder / ".cycle_times.png.tmp"
    tmp.write_bytes(png)
    tmp.replace(folder / "cycle_times.png")
    return folder
