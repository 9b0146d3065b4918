"""The run screen's cycle-time panel: last and best cycle, and the time of each instruction.

A programmer speeds a program up by looking at where its cycle spends its time: the panel shows
the snapshot's ``cycle_time`` (docs/api.md) — the last cycle (and whether it reached the end),
the best one in this operating mode, the cycle in progress — and per program line the seconds
of the cycle shown next to the best cycle's, with the instruction's text. It stays hidden until
the loaded program has run once.
"""

from __future__ import annotations

from typing import Any, Mapping

from rich.table import Table
from rich.text import Text
from textual.widgets import Static

#: Most instruction rows shown (the slowest of the rest are left out; the controller sends 200).
MAX_ROWS = 12


def _seconds(value: Any) -> str:
    return f"{float(value):.3f} s" if isinstance(value, (int, float)) else "-"


def cycle_summary(cycle: Mapping[str, Any]) -> str:
    """One line: ``last 4.213 s (complete) · best 4.100 s · running 1.200 s``."""
    parts = []
    if cycle.get("last") is not None:
        done = "" if cycle.get("last_complete") else " (stopped before the end)"
        parts.append(f"last {_seconds(cycle['last'])}{done}")
    if cycle.get("best") is not None:
        parts.append(f"best {_seconds(cycle['best'])}")
    if cycle.get("running") is not None:
        parts.append(f"running {_seconds(cycle['running'])}")
    return " · ".join(parts) if parts else "no cycle yet: run the program from its start"


def instruction_rows(cycle: Mapping[str, Any], lines: list[str], limit: int = MAX_ROWS) -> list[tuple[int, str, str, str, str]]:
    """(line, seconds, best, difference, instruction text) per line, the slowest ``limit``
    ones, in line order."""
    rows = [r for r in cycle.get("per_line") or () if isinstance(r, Mapping) and isinstance(r.get("line"), int)]
    rows = sorted(rows, key=lambda r: -float(r.get("seconds") or 0.0))[:limit]
    out = []
    for r in sorted(rows, key=lambda r: r["line"]):
        line = r["line"]
        text = lines[line - 1].strip() if 1 <= line <= len(lines) else ""
        best = r.get("best")
        diff = f"{float(r['seconds']) - float(best):+.3f}" if isinstance(best, (int, float)) else ""
        out.append((line, _seconds(r.get("seconds")), _seconds(best), diff, text[:40]))
    return out


class CycleTimePanel(Static):
    """Cycle times of the loaded program (hidden until there is one)."""

    DEFAULT_CSS = """
    CycleTimePanel {
        display: none;
        height: auto;
        max-height: 16;
        border-top: solid $primary;
        padding: 0 1;
    }
    CycleTimePanel.-shown {
        display: block;
    }
    """

    def show_cycle(self, cycle: Mapping[str, Any], program_lines: list[str]) -> None:
        """Show ``cycle`` (the snapshot's ``cycle_time``) with the program's text lines."""
        shown = any(cycle.get(k) is not None for k in ("last", "best", "running"))
        self.set_class(shown, "-shown")
        if not shown:
            return
        table = Table(box=None, padding=(0, 1), show_edge=False, title_justify="left",
                      title=Text("Cycle time  " + cycle_summary(cycle), style="bold"))
        for name, justify in (("line", "right"), ("time", "right"), ("best", "right"), ("Δ", "right"), ("instruction", "left")):
            table.add_column(name, justify=justify)
        for line, seconds, best, diff, text in instruction_rows(cycle, program_lines):
            style = "yellow" if diff.startswith("+") and diff != "+0.000" else ""
            table.add_row(str(line), seconds, best, Text(diff, style=style), text)
        self.update(table)
