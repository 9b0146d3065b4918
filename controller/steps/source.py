"""Source positions: where in a program file an instruction was written.

Every motion request, every I/O step and every error of a run carries one, from the
interpreter that reads the line to the kernel that executes it (the run's line cursor).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SourceRef:
    """Where a request came from: program file, 1-based line and column, the instruction text."""

    file: str
    line: int
    column: int = 1
    text: str = ""

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"
