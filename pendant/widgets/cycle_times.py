"""The run screen's cycle-time panel: last and best cycle, and the time of each instruction.

A programmer speeds a program up by looking at where its cycle spends its time: the panel shows
the snapshot's ``cycle_time`` (docs/api.md) — the last cycle (and whether it reached the end),
the best one in this operating mode, the cycle in progress — and per program line the seconds
of the cycle shown next to the best cycle's, with the instruction's text. It stays hidden until
the loaded program has run once.
"""

from __future__ import annotations

import ntpath
import time
from typing import Any, Mapping

from rich.table import Table
from rich.text import Text
from textual.widgets import Static

#: Most instruction rows shown (the slowest of the rest are left out; the controller sends 200).
MAX_ROWS = 12
#: Longest file name shown in the line column (a longer one is cut).
MAX_FILE = 40
#: Least time between two drawings of a cycle in progress [s]: its figures change with every
#: state; a person reads them at this pace, and each drawing lays the panel out again.
RUNNING_PERIOD = 1.0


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


def file_of(row: Mapping[str, Any]) -> str:
    """The program file an instruction row names (``file``: relative to the programs folder, as
    the controller's snapshot has it; a path is cut to its name), "" when it names none."""
    file = row.get("file")
    if not isinstance(file, str) or not file:
        return ""
    return ntpath.basename(file)[:MAX_FILE]


def program_of(row: Mapping[str, Any], program: str) -> str:
    """The program (file stem, lower case) an instruction row belongs to: its ``file`` when the
    controller names one (a CALLed program), else ``program``."""
    file = file_of(row)
    return ntpath.splitext(file)[0].lower() if file else program


def instruction_rows(cycle: Mapping[str, Any], lines: list[str], limit: int = MAX_ROWS, program: str = "",
                     called: Mapping[str, list[str]] | None = None) -> list[tuple[str, str, str, str, str]]:
    """(where, seconds, best, difference, instruction text) per instruction, the slowest
    ``limit`` ones, in program order; ``where`` is the line, or ``file:line`` for a line of a
    CALLed program, with the file as the controller names it (``called``: its text lines, by
    program)."""
    rows = [r for r in cycle.get("per_line") or () if isinstance(r, Mapping) and isinstance(r.get("line"), int)]
    rows = sorted(rows, key=lambda r: -float(r.get("seconds") or 0.0))[:limit]
    out = []
    main = program.lower()
    for r in sorted(rows, key=lambda r: (program_of(r, main) != main, program_of(r, main), r["line"])):
        line, owner = r["line"], program_of(r, main)
        text_lines = lines if owner == main else (called or {}).get(owner, [])
        text = text_lines[line - 1].strip() if 1 <= line <= len(text_lines) else ""
        best = r.get("best")
        diff = f"{float(r['seconds']) - float(best):+.3f}" if isinstance(best, (int, float)) else ""
        where = str(line) if owner == main else f"{file_of(r)}:{line}"   # file:line as the checker writes it
        out.append((where, _seconds(r.get("seconds")), _seconds(best), diff, text[:40]))
    return out


def called_programs(cycle: Mapping[str, Any], program: str) -> set[str]:
    """The CALLed programs the cycle's rows name (their text is needed for the panel)."""
    return {program_of(r, program.lower()) for r in cycle.get("per_line") or () if isinstance(r, Mapping)} - {program.lower()}


class CycleTimePanel(Static):
    """Cycle times of the loaded program (hidden until there is one)."""

    DEFAULT_CSS = """
    CycleTimePanel {
        display: none;
        height: auto;
        max-height: 35%;
        border-top: solid $primary;
        padding: 0 1;
    }
    CycleTimePanel.-shown {
        display: block;
    }
    """

    _key: tuple | None = None   # what is drawn
    _drawn_at = float("-inf")   # monotonic time of the last drawing
    _height: tuple | None = None  # (width, lines) of the table drawn: the same again needs no new layout

    def show_cycle(self, cycle: Mapping[str, Any], program_lines: list[str], program: str = "",
                   called: Mapping[str, list[str]] | None = None) -> None:
        """Show ``cycle`` (the snapshot's ``cycle_time``) with the program's text lines (and
        those of the programs it CALLs)."""
        shown = any(cycle.get(k) is not None for k in ("last", "best", "running"))
        self.set_class(shown, "-shown")
        if not shown:
            return
        # drawn only when what it shows changed, and a cycle in progress at most once a
        # RUNNING_PERIOD (idle with a table it was redrawn ten times a second)
        now = time.monotonic()
        if cycle.get("running") is not None and now - self._drawn_at < RUNNING_PERIOD:
            return
        # as many rows as the panel's share of the screen holds (title, header): the listing
        # keeps the rest (at 80x24 the panel took all but three lines of it)
        limit = max(2, min(MAX_ROWS, int(self.app.size.height * 0.35) - 3))
        rows = instruction_rows(cycle, program_lines, limit, program, called)
        key = (cycle_summary(cycle), tuple(rows))
        if key == self._key:
            return
        self._key, self._drawn_at = key, now
        table = Table(box=None, padding=(0, 1), show_edge=False, title_justify="left",
                      title=Text("Cycle time  " + cycle_summary(cycle), style="bold"))
        # one row per instruction: the figures and file:line whole, a long instruction cut, never
        # wrapped (wrapped, at 80x24 it cost a row and squeezed file:line to "pallet…")
        for i, (name, justify) in enumerate((("line", "right"), ("time", "right"), ("best", "right"), ("Δ", "right"))):
            table.add_column(name, justify=justify, no_wrap=True, min_width=max([len(name), *(len(r[i]) for r in rows)]))
        table.add_column("instruction", no_wrap=True, overflow="ellipsis")
        for where, seconds, best, diff, text in rows:
            style = "yellow" if diff.startswith("+") and diff != "+0.000" else ""
            table.add_row(where, seconds, best, Text(diff, style=style), text)
        # a new layout of the screen only when the panel's height changes (a cycle in progress
        # changes its figures every second, not its rows)
        width = self.content_region.width
        height = (width, len(self.app.console.render_lines(table, self.app.console.options.update_width(max(width, 1)))))
        self.update(table, layout=height != self._height)
        self._height = height
