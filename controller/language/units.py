"""Units written in programs, and their conversion to SI: the one place this edge converts.

A program writes ``V=100mm/s``, ``VJ=20%``, ``Z=5mm``, ``WAIT 0.5s``. Each unit has a dimension;
an option accepts exactly one dimension, so ``V=20%`` or a bare ``V=20`` is an error. Units
that people plausibly type but the language does not accept (``m/s``, ``deg``, ...) are still
recognised by the lexer so that the checker can say what to write instead.
"""

from __future__ import annotations

# unit -> (dimension, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "mm/s": ("speed", 1e-3),
    "mm": ("length", 1e-3),
    "%": ("percent", 1e-2),
    "s": ("time", 1.0),
    "ms": ("time", 1e-3),
}

# Recognised so the message can be specific, but never accepted.
FOREIGN_UNITS = ("m/s", "cm/s", "deg/s", "mm/min", "cm", "m", "deg", "rad", "min")

# Longest first, so that "mm/s" wins over "mm" and "ms" over "m".
ALL_UNITS = tuple(sorted((*UNITS, *FOREIGN_UNITS), key=len, reverse=True))

DIMENSION_UNIT = {"speed": "mm/s", "length": "mm", "percent": "%", "time": "s"}
DIMENSION_WORD = {"speed": "a speed", "length": "a length", "percent": "a percentage",
                  "time": "a time"}


def to_si(value: float, unit: str) -> float:
    """``value`` written in ``unit`` (one of :data:`UNITS`) in SI (m/s, m, fraction, s)."""
    return value * UNITS[unit][1]
