"""Fuzzing the language: mutants of the shipped programs through the file reader, the parser,
the checker, the interpreter and (a sample of the clean ones) the planner.

Prints one JSON object (issue 12's targets at N = 100,000: 0 crashes, 0 checks over 1 s,
0 positions outside the text, peak memory under 200 MB):

- ``crashes``: exceptions other than ProgramError (PlanningError too, from the planner), by
  type and place, with the first mutant of each kept in ``crash_samples`` (shortened);
- ``slow_checks``: mutants whose read + parse + check took over 1 s (wall time, this machine:
  other work on it inflates the figure);
- ``bad_positions``: errors whose line or column lies outside the text, or whose printed form
  is longer than its window allows (a line copied whole);
- ``rss_start_mb``, ``rss_peak_mb``: the process's resident memory before the first mutant
  and at its peak (``ru_maxrss``), the robot model and libraries included;
- ``check_s``: mean and max time of one check, and the slowest mutant checked again alone at
  the end (``slowest_again``: a real cost, or a moment the machine was busy); the peer in the
  same run is the check of the unmutated shipped programs (``shipped_check_ms``);
- ``clean``: mutants without any error; ``planned``: how many of them were planned (at most
  ``--plan-max``, as planning takes ~0.5 s), ``planning_errors``: refused with a PlanningError
  that names its program line.

Mutations (several per mutant): byte flips and random bytes (the file may stop being UTF-8),
deletion and duplication of tokens and lines, line breaks changed to CR or CRLF, long lines
(runs of a token or of ``é``), deep nesting (parentheses, NOT, signs, functions), long operator
chains, and unicode (letters, combining marks, line and paragraph separators, NEL, BOM).

Not collected by pytest (the file name does not start with ``test_``). Run:
``PYTHONPATH=$PWD python tests/benchmarks/fuzz_language.py [--n 100000] [--seed 1]``.
"""

from __future__ import annotations

import argparse
import json
import random
import resource
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from controller.errors import PlanningError, ProgramError
from controller.language import Interpreter, ProgramLibrary, check_text
from controller.language.actions import Motion
from controller.language.files import read_text
from controller.language.interpreter import dry_run
from controller.language.lexer import split_lines
from controller.language.limits import ERROR_WINDOW
from controller.planner import Planner
from controller.robot import load_robot

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
TOKENS = ["MOVJ", "MOVL", "MOVC", "MOVS", "IF", "THEN", "ENDIF", "WHILE", "ENDWHILE", "FOR",
          "ENDFOR", "LOOP", "ENDLOOP", "END", "POINTS", "PROGRAM", "VAR", "CALL", "WAIT", "SET",
          "TOOL", "FRAME", "OFFS", "CART", "JOINT", "FINE", "Z=20mm", "V=100mm/s", "VJ=40%",
          "DI[1]", "DO[1]", "=", "(", ")", ",", "+", "-", "*", "/", "<", "<>", "AND", "OR",
          "NOT", "MOD", "1e999", "9" * 40, "0", "-1", "0.5s", "2sec", "%", ";", "#", "\t"]
UNICODE = ["\u00e9", "e\u0301", "\u2028", "\u2029", "\x85", "\ufeff", "\u202e", "\u0394",
           "\U0001f916", "\x00", "\x0b", "\x0c", "\u00a0", "\u3000", "\ud7ff"]
SHOWN = 300     # characters of a crashing mutant kept in the report


class Mutator:
    """Random edits of a program's text (str) or bytes."""

    def __init__(self, rng: random.Random):
        self.rng = rng

    def mutate(self, text: str) -> bytes:
        rng = self.rng
        for _ in range(rng.randint(1, 4)):
            text = getattr(self, rng.choice(self.TEXT_EDITS))(text)
        data = text.encode("utf-8")
        if rng.random() < 0.15:
            data = self.bytes_edit(data)
        return data

    TEXT_EDITS = ("token_delete", "token_duplicate", "token_insert", "line_delete",
                  "line_duplicate", "line_breaks", "long_line", "nesting", "chain", "unicode")

    def _pos(self, text: str) -> int:
        return self.rng.randint(0, len(text)) if text else 0

    def _token_span(self, text: str) -> tuple[int, int]:
        """Start and end of a whitespace-separated word."""
        if not text.strip():
            return 0, 0
        i = self._pos(text) % len(text)
        while i < len(text) and text[i].isspace():
            i += 1
        start = i
        while start > 0 and not text[start - 1].isspace():
            start -= 1
        end = i
        while end < len(text) and not text[end].isspace():
            end += 1
        return start, end

    def token_delete(self, text: str) -> str:
        a, b = self._token_span(text)
        return text[:a] + text[b:]

    def token_duplicate(self, text: str) -> str:
        a, b = self._token_span(text)
        return text[:b] + " " + text[a:b] + text[b:]

    def token_insert(self, text: str) -> str:
        i = self._pos(text)
        return text[:i] + f" {self.rng.choice(TOKENS)} " + text[i:]

    def _lines(self, text: str) -> list[str]:
        return text.split("\n")

    def line_delete(self, text: str) -> str:
        lines = self._lines(text)
        del lines[self.rng.randrange(len(lines))]
        return "\n".join(lines)

    def line_duplicate(self, text: str) -> str:
        lines = self._lines(text)
        i = self.rng.randrange(len(lines))
        lines[i:i] = [lines[i]] * self.rng.randint(1, 3)
        return "\n".join(lines)

    def line_breaks(self, text: str) -> str:
        return text.replace("\n", self.rng.choice(["\r", "\r\n", "\n\r", "\r\r\n"]))

    def long_line(self, text: str) -> str:
        rng = self.rng
        count = rng.choice([100, 1_000, 5_000, 10_000, 25_000])
        piece = rng.choice(["\u00e9", "x", "1 + ", "P1 ", "(", ")", "; comment ", "\t", "#"])
        i = self._pos(text)
        return text[:i] + piece * (count // len(piece)) + text[i:]

    def nesting(self, text: str) -> str:
        rng = self.rng
        depth = rng.choice([10, 63, 64, 65, 200, 1_000, 5_000])
        kind = rng.randrange(4)
        inner = ("(" * depth + "1" + ")" * depth, "NOT " * depth + "ON", "-" * depth + "1",
                 "ABS(" * depth + "1" + ")" * depth)[kind]
        return self._into_expression(text, inner)

    def chain(self, text: str) -> str:
        rng = self.rng
        terms = rng.choice([100, 1_100, 3_000, 5_000])
        op = rng.choice([" + ", " - ", "*", " AND ", " OR ", " MOD ", " = "])
        operand = "ON" if op in (" AND ", " OR ") else "1"
        return self._into_expression(text, op.join([operand] * terms))

    def _into_expression(self, text: str, expr: str) -> str:
        """Put ``expr`` after a random '=' of the text (or at a random place)."""
        places = [i for i, ch in enumerate(text) if ch == "="]
        i = self.rng.choice(places) + 1 if places else self._pos(text)
        j = i
        while j < len(text) and text[j] not in "\n\r":
            j += 1
        cut = self.rng.random() < 0.5       # replace the rest of the line, or insert
        return text[:i] + " " + expr + (text[j:] if cut else " " + text[i:])

    def unicode(self, text: str) -> str:
        i = self._pos(text)
        chars = "".join(self.rng.choice(UNICODE) for _ in range(self.rng.randint(1, 5)))
        return text[:i] + chars + text[i:]

    def bytes_edit(self, data: bytes) -> bytes:
        rng = self.rng
        out = bytearray(data)
        for _ in range(rng.randint(1, 3)):
            if not out:
                break
            k = rng.randrange(len(out))
            if rng.random() < 0.5:
                out[k] ^= 1 << rng.randrange(8)
            else:
                out[k] = rng.randrange(256)
        return bytes(out)


def positions_ok(text: str | None, errors: list[ProgramError]) -> bool:
    """Every error inside the text, printed within its window."""
    lines = split_lines(text) if text is not None else None
    for e in errors:
        if e.line < 1 or e.column < 1:
            return False
        if lines is not None:
            if lines and e.line > len(lines):
                return False
            line = lines[e.line - 1] if lines else ""
            if e.column > len(line) + 1:
                return False
        if len(str(e)) > len(e.location) + 9 * ERROR_WINDOW:     # message, line, caret
            return False
    return True


def rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=100_000, help="number of mutants")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--plan-max", type=int, default=1_000,
                    help="plan at most this many clean mutants (planning takes ~0.5 s)")
    args = ap.parse_args()

    rng = random.Random(args.seed)
    robot = load_robot("sr4c")
    planner = Planner(robot)
    shipped = {p.name: p.read_text(encoding="utf-8") for p in sorted(PROGRAMS.glob("*.prg"))}
    mutator = Mutator(rng)

    with tempfile.TemporaryDirectory(prefix="fuzz_language_") as tmp:
        folder = Path(tmp)
        for name, text in shipped.items():       # what CALL finds
            (folder / name).write_text(text, encoding="utf-8")
        library = ProgramLibrary(folder, robot)
        mutants = folder / "mutants"               # its own folder: the library stays as it is
        mutants.mkdir()

        t0 = time.perf_counter()
        for name, text in shipped.items():
            check_text(text, name, robot, library)
        shipped_ms = (time.perf_counter() - t0) / len(shipped) * 1e3

        rss_start = rss_mb()
        crashes: Counter = Counter()
        samples: dict[str, str] = {}
        slow = bad_positions = clean = planned = planning_errors = unreadable = 0
        total_s = max_s = 0.0
        slowest = ("", b"")
        started = time.perf_counter()

        def crash(where: str, exc: BaseException, data: bytes) -> None:
            tb = exc.__traceback__
            while tb is not None and tb.tb_next is not None:
                tb = tb.tb_next
            place = f"{tb.tb_frame.f_code.co_filename.split('/')[-1]}:{tb.tb_lineno}" if tb else ""
            key = f"{where}: {type(exc).__name__} at {place}"
            crashes[key] += 1
            samples.setdefault(key, data[:SHOWN].decode("utf-8", errors="replace"))

        for k in range(args.n):
            if k and k % 10_000 == 0:
                print(f"... {k} mutants, {sum(crashes.values())} crashes, "
                      f"{time.perf_counter() - started:.0f} s", file=sys.stderr, flush=True)
            name = rng.choice(sorted(shipped))
            data = mutator.mutate(shipped[name])
            mutant = mutants / name                 # so that PROGRAM matches the file's name
            mutant.write_bytes(data)
            t = time.perf_counter()
            text = None
            try:
                try:
                    text = read_text(mutant)
                except ProgramError as exc:
                    unreadable += 1
                    errors = [exc]
                    program = None
                else:
                    program, errors = check_text(text, str(mutant), robot, library)
            except Exception as exc:                    # noqa: BLE001 - what we count
                crash("check", exc, data)
                continue
            finally:
                dt = time.perf_counter() - t
                total_s += dt
                if dt > max_s:
                    max_s, slowest = dt, (name, data)
                slow += dt > 1.0
            if not positions_ok(text, errors):
                bad_positions += 1
                samples.setdefault("bad_position", data[:SHOWN].decode("utf-8", "replace"))
            if errors or program is None:
                continue
            clean += 1
            try:
                actions = dry_run(Interpreter(program, robot, library, step_limit=20_000),
                                  max_actions=2_000)
            except ProgramError:
                continue
            except Exception as exc:                    # noqa: BLE001
                crash("run", exc, data)
                continue
            if planned >= args.plan_max:
                continue
            planned += 1
            try:
                planner.plan([a.request for a in actions if isinstance(a, Motion)], robot.home)
            except PlanningError as exc:
                if exc.source is None or exc.source.line < 1:
                    crash("plan (no position)", exc, data)
                else:
                    planning_errors += 1
            except Exception as exc:                    # noqa: BLE001
                crash("plan", exc, data)

        # the slowest mutant again, alone: a real cost, or the machine busy at that moment?
        mutant = mutants / slowest[0]
        mutant.write_bytes(slowest[1])
        t = time.perf_counter()
        try:
            check_text(read_text(mutant), str(mutant), robot, library)
        except ProgramError:
            pass
        recheck_s = time.perf_counter() - t

    print(json.dumps({
        "n": args.n, "seed": args.seed,
        "crashes": sum(crashes.values()), "crash_kinds": dict(crashes),
        "slow_checks": slow, "bad_positions": bad_positions,
        "rss_start_mb": round(rss_start, 1), "rss_peak_mb": round(rss_mb(), 1),
        "check_s": {"mean": round(total_s / max(args.n, 1), 5), "max": round(max_s, 3),
                    "slowest_again": round(recheck_s, 4),
                    "slowest_mutant": {"program": slowest[0], "bytes": len(slowest[1]),
                                       "start": slowest[1][:120].decode("utf-8", "replace")}},
        "shipped_check_ms": round(shipped_ms, 2),
        "unreadable": unreadable, "clean": clean, "planned": planned,
        "planning_errors": planning_errors,
        "wall_s": round(time.perf_counter() - started, 1),
        "crash_samples": samples,
    }, indent=1))


if __name__ == "__main__":
    main()
