"""What every ``controller`` sub-command parses the same way: one-line usage errors, finite
numbers, the interpolation period, input states and program names.

Units at this edge: a plain ``--period`` number is **milliseconds** (``4``); ``4ms`` and
``0.004s`` say the unit. Failures of the user's input raise :class:`UsageError` (exit code 2)
or :class:`~controller.errors.ControllerError` (exit code 1); ``controller.cli.main`` prints
either as one line.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

from controller.errors import ControllerError

#: Where a program name (no path) is looked up.
DEFAULT_PROGRAMS = Path("programs")
SUFFIX = ".prg"
#: The interpolation period's range [s].
PERIOD_RANGE = (0.001, 0.016)
PERIOD_HELP = ("interpolation period, 1 to 16 ms: 4ms or 0.004s; a plain number is ms "
               "(default 4ms)")
#: Digital inputs DI[1..16].
N_INPUTS = 16

_PERIOD = re.compile(r"^\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*(ms|s)?\s*$", re.IGNORECASE)


class UsageError(Exception):
    """A command line that cannot work (exit code 2); the text says what to write instead."""


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr (what is wrong, where the help is)."""

    def error(self, message: str):  # noqa: D401 - argparse's hook
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def finite_float(text: str) -> float:
    """argparse type: a finite number (nan and inf are refused with what to write)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number; give a finite value")
    return value


def parse_period(text: str | float, check_range: bool = True) -> float:
    """``--period``: ``4``, ``4ms`` or ``0.004s`` -> seconds, within 1 to 16 ms (any positive
    period with ``check_range=False``)."""
    m = _PERIOD.match(str(text))
    if not m:
        raise UsageError(f"--period {text}: not a period; write 4ms or 0.004s (a plain number is ms)")
    value = float(m.group(1)) * (1.0 if (m.group(2) or "ms").lower() == "s" else 1e-3)
    low, high = PERIOD_RANGE
    if not check_range:
        if not (math.isfinite(value) and 0 < value <= 1.0):
            raise UsageError(f"period {text}: give a positive period up to 1 s, e.g. 4ms or 0.004s")
        return value
    if not (math.isfinite(value) and low - 1e-12 <= value <= high + 1e-12):
        raise UsageError(f"--period must be 1 to 16 ms, got {text} (write e.g. 4ms or 0.004s; "
                         "a plain number is ms)")
    return value


def parse_inputs(specs: list[str]) -> dict[int, bool]:
    """``--input N=ON|OFF`` options -> {N: state} (1-based)."""
    states: dict[int, bool] = {}
    for spec in specs:
        index, _, value = spec.partition("=")
        index = index.strip()
        if not index.isdigit() or not 1 <= int(index) <= N_INPUTS or value.strip().upper() not in ("ON", "OFF"):
            raise UsageError(f"--input {spec!r}: write N=ON or N=OFF with N from 1 to {N_INPUTS}")
        states[int(index)] = value.strip().upper() == "ON"
    return states


def inputs_tuple(states: dict[int, bool]) -> tuple[bool, ...]:
    """{N: state} -> the 16 inputs DI[1..16] (others OFF)."""
    inputs = [False] * N_INPUTS
    for index, value in states.items():
        inputs[index - 1] = value
    return tuple(inputs)


def _known(programs: Path) -> str:
    names = sorted(p.stem for p in programs.glob(f"*{SUFFIX}")) if programs.is_dir() else []
    return ", ".join(names) if names else "none"


def _looks_like_path(arg: str) -> bool:
    return arg.endswith(SUFFIX) or "/" in arg or (sys.platform == "win32" and "\\" in arg)


def resolve_program(arg: str, programs: Path = DEFAULT_PROGRAMS) -> Path:
    """A program argument: a path to a file, or a name looked up as ``NAME.prg`` in ``programs``
    (never a folder of that name). Raises ControllerError naming both places when neither is."""
    path = Path(arg)
    if path.is_file():
        if path.suffix != SUFFIX:
            raise ControllerError(f"{arg}: not a program file; programs are {SUFFIX} files")
        return path
    if _looks_like_path(arg):
        if path.is_dir():
            raise ControllerError(f"{arg}: is a folder, not a program; give a .prg file or a "
                                  f"program name in {programs}/")
        raise ControllerError(f"{arg}: no such program file; give a .prg file or a program name "
                              f"in {programs}/ (there: {_known(programs)})")
    named = programs / f"{arg}{SUFFIX}"
    if named.is_file():
        return named
    raise ControllerError(f"no program {arg}: there is no {named} (programs there: "
                          f"{_known(programs)}); give a .prg file or one of those names")


def resolve_check_argument(arg: str, programs: Path = DEFAULT_PROGRAMS) -> tuple[Path, bool]:
    """``controller check``'s argument: (path, is_folder). A name is a program first
    (``programs/NAME.prg``); a folder is taken as a folder only when no such program exists or
    the argument ends in ``/``. A missing ``.prg`` path is returned for the checker to report."""
    path = Path(arg)
    if path.is_file():
        return path, False
    if arg.endswith("/") and path.is_dir():
        return path, True
    if not _looks_like_path(arg) and (programs / f"{arg}{SUFFIX}").is_file():
        return programs / f"{arg}{SUFFIX}", False
    if path.is_dir():
        return path, True
    if arg.endswith(SUFFIX):
        return path, False            # the checker says file:1:1: no such program file
    return resolve_program(arg, programs), False
