"""Collecting the errors of one program with bounded memory.

A broken text can hold an error in every character (10,000 stray ``é`` on a line are 10,000
errors). :class:`ErrorLog` keeps only the first :data:`~controller.language.limits.MAX_ERRORS`
in line and column order, whatever order they are found in, and counts the rest; the report
ends with one :class:`~controller.errors.MoreErrors` ("and N more errors") for them.
"""

from __future__ import annotations

import heapq
from typing import Iterable

from controller.errors import MoreErrors, ProgramError
from controller.language.limits import MAX_ERRORS


class ErrorLog:
    """The first ``limit`` errors by (line, column, order found), and the count of all.

    The default keeps one more than are reported, so the report can say where the first
    error left out is.

    Has the ``append`` of a list, so the lexer, parser and checker report into it as before.
    """

    def __init__(self, limit: int = MAX_ERRORS + 1):
        self.limit = limit
        self.total = 0
        self._heap: list[tuple[int, int, int, ProgramError]] = []   # max-heap by negated keys

    def append(self, error: ProgramError) -> None:
        self.total += 1
        item = (-error.line, -error.column, -self.total, error)
        if len(self._heap) < self.limit:
            heapq.heappush(self._heap, item)
        elif item[:3] > self._heap[0][:3]:
            heapq.heapreplace(self._heap, item)

    def extend(self, errors: Iterable[ProgramError]) -> None:
        for e in errors:
            self.append(e)

    def __len__(self) -> int:
        return self.total

    def sorted(self) -> list[ProgramError]:
        """The errors kept, in line and column order (of one position, in the order found)."""
        return [item[3] for item in sorted(self._heap, key=lambda i: (-i[0], -i[1], -i[2]))]


    def report(self) -> list[ProgramError]:
        """The errors to report: all, or the first MAX_ERRORS and a MoreErrors for the rest."""
        return merge(self.sorted(), total=self.total)


def count(errors: Iterable[ProgramError]) -> int:
    """How many errors a report stands for (a MoreErrors counts as the errors it left out)."""
    return sum(e.count if isinstance(e, MoreErrors) else 1 for e in errors)


def merge(*reports: Iterable[ProgramError], total: int | None = None) -> list[ProgramError]:
    """One report of several (the parser's and the checker's): in line and column order, each
    (line, column, message) once, the first MAX_ERRORS and then a MoreErrors for the rest.

    ``total`` is how many errors the reports stand for when more were found than they hold.
    """
    plain: list[ProgramError] = []
    more: list[MoreErrors] = []
    for r in reports:
        for e in r:
            (more if isinstance(e, MoreErrors) else plain).append(e)
    plain.sort(key=lambda e: (e.line, e.column))
    seen: set[tuple[int, int, str]] = set()
    unique: list[ProgramError] = []
    for e in plain:
        key = (e.line, e.column, e.message)
        if key not in seen:
            seen.add(key)
            unique.append(e)
    if total is None:
        total = len(plain) + sum(m.count for m in more)
    rest = total - (len(plain) - len(unique)) - min(len(unique), MAX_ERRORS)
    if rest <= 0:
        return unique[:MAX_ERRORS]
    # where the first error left out is (at worst the last one shown)
    candidates = unique[MAX_ERRORS:MAX_ERRORS + 1] + more or unique[-1:]
    anchor = min(candidates, key=lambda m: (m.line, m.column))
    return unique[:MAX_ERRORS] + [MoreErrors(rest, anchor.file, anchor.line, anchor.column)]
