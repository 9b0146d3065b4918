"""Simulated peripherals: the cell file that says how the cell answers the robot's outputs.

A cell file (YAML, ``programs/cell.yaml`` beside the programs) wires the controller's digital
outputs to its inputs the way an offline simulator wires signals to smart components, so stored
programs that wait for sensors run unattended::

    plant: dynamics           # the emulated drives' plant: dynamics (the default) or inertia
    initial:                  # input states at start (default: every input OFF)
      DI[3]: OFF
    rules:
      - when: DO[1] ON        # an edge of an output ...
        then: DI[2] ON        # ... sets an input ...
        after: 0.1s           # ... this long after it (default 0)
      - pulse: DI[1]          # a conveyor: DI[1] is ON for `width` at the start of every period
        every: 4s
        width: 1s
        start: 0.5s           # first pulse (default 0)
      - toggle: DI[5]         # a part-present sensor that flips every `every` (first at start+every)
        every: 2.5s

Times are seconds (``0.4``, ``0.4s``) or milliseconds (``400ms``); every number must be finite
and within :data:`MAX_TIME`. An input is driven either by periodic rule (one of them) or by
``when`` rules, never both. Errors name ``file:line`` and what to write.

:class:`CellSimulator` steps on controller time (``step(now, outputs)``, once per cycle):
an output edge seen at a step schedules its reactions at ``now + after``; periodic inputs
are functions of time. The same outputs at the same times give the same inputs (no wall clock,
no randomness).
"""

from __future__ import annotations

import heapq
import math
import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from controller.cell import PLANTS
from controller.errors import CellFileError
from controller.files_safe import compose_yaml

#: Channels of the virtual I/O (DI[1..16], DO[1..16]).
N_CHANNELS = 16
#: Largest time in a cell file [s] (delays, periods, starts).
MAX_TIME = 3600.0
#: Size limits of a cell file.
MAX_BYTES = 64 * 1024
MAX_RULES = 256
#: The cell file's name beside the programs, loaded when present.
DEFAULT_NAME = "cell.yaml"

_SIGNAL = re.compile(r"^\s*(DI|DO)\s*\[\s*(\d{1,3})\s*\]\s*$", re.IGNORECASE)
_SIGNAL_STATE = re.compile(r"^\s*(DI|DO)\s*\[\s*(\d{1,3})\s*\]\s*(?:=\s*)?(\w+)\s*$", re.IGNORECASE)
_TIME = re.compile(r"^\s*([-+]?[0-9.eE+-]+|[-+]?inf(?:inity)?|nan)\s*(ms|s)?\s*$", re.IGNORECASE)

_RULE_KEYS = {"when": ("when", "then", "after"), "pulse": ("pulse", "every", "width", "start"),
              "toggle": ("toggle", "every", "start")}


@dataclass(frozen=True)
class Reaction:
    """``when DO[output] turns value, DI[input] turns result after delay`` (indices 1-based)."""

    output: int
    value: bool
    input: int
    result: bool
    delay: float       # s
    line: int


@dataclass(frozen=True)
class Periodic:
    """A periodic input: ``kind`` ``"pulse"`` (ON for ``width`` every ``every``) or ``"toggle"``
    (flips every ``every``); ``start`` [s] is the first pulse / the time counting starts."""

    kind: str
    input: int
    every: float       # s
    width: float       # s (pulse only)
    start: float       # s
    line: int


@dataclass(frozen=True)
class CellFile:
    """A parsed, validated cell file."""

    path: str
    initial: tuple[tuple[int, bool], ...]
    reactions: tuple[Reaction, ...]
    periodic: tuple[Periodic, ...]
    #: ``plant:`` the emulated drives' plant (``inertia`` or ``dynamics``), None: the default
    plant: str | None = None

    @property
    def driven_inputs(self) -> tuple[int, ...]:
        """The 1-based inputs the cell file drives (sorted)."""
        return tuple(sorted({r.input for r in self.reactions} | {p.input for p in self.periodic}))


# --- parsing ----------------------------------------------------------------------------------


class _Parser:
    def __init__(self, path: str):
        self.path = path

    def fail(self, node, message: str):
        line = node.start_mark.line + 1 if node is not None else 1
        raise CellFileError(f"{self.path}:{line}: {message}")

    def scalar(self, node, what: str) -> str:
        if not isinstance(node, yaml.ScalarNode):
            self.fail(node, f"{what} must be a single value, not a list or mapping")
        return str(node.value)

    def signal(self, node, kind: str, what: str) -> int:
        text = self.scalar(node, what)
        m = _SIGNAL.match(text)
        if not m or m.group(1).upper() != kind:
            self.fail(node, f"{what}: {text!r} is not {kind}[N]; write e.g. {kind}[3]")
        return self.index(node, kind, int(m.group(2)))

    def index(self, node, kind: str, n: int) -> int:
        if not 1 <= n <= N_CHANNELS:
            self.fail(node, f"{kind}[{n}] does not exist: use an index from 1 to {N_CHANNELS}")
        return n

    def state(self, node, text: str, what: str) -> bool:
        word = text.strip().upper()
        if word not in ("ON", "OFF"):
            self.fail(node, f"{what}: {text.strip()!r} is not a state; write ON or OFF")
        return word == "ON"

    def signal_state(self, node, kind: str, what: str) -> tuple[int, bool]:
        text = self.scalar(node, what)
        m = _SIGNAL_STATE.match(text)
        if not m or m.group(1).upper() != kind:
            self.fail(node, f"{what}: {text!r} is not '{kind}[N] ON|OFF'; write e.g. {kind}[1] ON")
        return self.index(node, kind, int(m.group(2))), self.state(node, m.group(3), what)

    def time(self, node, what: str, low: float, low_open: bool = False) -> float:
        text = self.scalar(node, what)
        m = _TIME.match(text)
        value = math.nan
        if m:
            try:
                value = float(m.group(1)) * (1e-3 if (m.group(2) or "s").lower() == "ms" else 1.0)
            except ValueError:
                m = None
        if not m:
            self.fail(node, f"{what}: {text!r} is not a time; write seconds (0.4 or 0.4s) or "
                            "milliseconds (400ms)")
        bound = f"above {low:g}" if low_open else f"at least {low:g}"
        if not math.isfinite(value) or value > MAX_TIME or value < low or (low_open and value == low):
            self.fail(node, f"{what}: {text.strip()} is out of range; give a finite time {bound} s "
                            f"and at most {MAX_TIME:g} s")
        return value

    def mapping(self, node, what: str) -> dict[str, tuple]:
        """A mapping node as {key: (key_node, value_node)}; duplicate keys are errors."""
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, f"{what} must be a mapping of 'key: value' lines")
        out: dict[str, tuple] = {}
        for key_node, value_node in node.value:
            key = self.scalar(key_node, f"a key of {what}")
            if key in out:
                self.fail(key_node, f"{key!r} appears twice in {what}; keep one")
            out[key] = (key_node, value_node)
        return out

    def parse(self, text: str) -> CellFile:
        try:
            root = compose_yaml(text, MAX_BYTES)
        except yaml.YAMLError as exc:
            marked = isinstance(exc, yaml.MarkedYAMLError)
            mark = exc.problem_mark if marked else None
            line = mark.line + 1 if mark is not None else 1
            problem = (exc.problem if marked else None) or str(exc)
            raise CellFileError(f"{self.path}:{line}: not valid YAML ({problem}); "
                                "see the README's cell file section") from None
        except RecursionError:
            raise CellFileError(f"{self.path}:1: nested too deeply; a cell file is a mapping "
                                "with 'initial:' and a list of 'rules:'") from None
        if root is None:
            return CellFile(self.path, (), (), ())
        top = self.mapping(root, "the cell file")
        for key, (key_node, _) in top.items():
            if key not in ("initial", "rules", "plant"):
                self.fail(key_node, f"unknown key {key!r}; a cell file has 'initial:', 'rules:' and 'plant:'")
        plant = None
        if "plant" in top:
            node = top["plant"][1]
            plant = self.scalar(node, "plant").strip().lower()
            if plant not in PLANTS:
                self.fail(node, f"plant: {plant!r} is not a plant; write 'plant: dynamics' (the arm's "
                                "weight, friction, brakes: the default) or 'plant: inertia' (each axis a lone inertia)")
        initial = []
        if "initial" in top:
            node = top["initial"][1]
            if not (isinstance(node, yaml.ScalarNode) and node.value in ("", "~", "null")):
                for key, (key_node, value_node) in self.mapping(node, "initial").items():
                    index = self.signal(key_node, "DI", "initial")
                    initial.append((index, self.state(value_node, self.scalar(value_node, key), key)))
        reactions: list[Reaction] = []
        periodic: list[Periodic] = []
        if "rules" in top:
            node = top["rules"][1]
            if isinstance(node, yaml.ScalarNode) and node.value in ("", "~", "null"):
                node = None
            elif not isinstance(node, yaml.SequenceNode):
                self.fail(node, "rules must be a list, one '- when: ...' / '- pulse: ...' / "
                                "'- toggle: ...' item per rule")
            items = node.value if node is not None else []
            if len(items) > MAX_RULES:
                self.fail(items[MAX_RULES], f"more than {MAX_RULES} rules; split the cell")
            for item in items:
                self.rule(item, reactions, periodic)
        self.check_conflicts(reactions, periodic)
        return CellFile(self.path, tuple(initial), tuple(reactions), tuple(periodic), plant)

    def rule(self, item, reactions: list, periodic: list) -> None:
        fields = self.mapping(item, "a rule")
        kinds = [k for k in _RULE_KEYS if k in fields]
        line = item.start_mark.line + 1
        if len(kinds) != 1:
            self.fail(item, "each rule needs exactly one of 'when:' (an output edge), 'pulse:' "
                            "or 'toggle:' (a periodic input)")
        kind = kinds[0]
        for key, (key_node, _) in fields.items():
            if key not in _RULE_KEYS[kind]:
                self.fail(key_node, f"unknown key {key!r} in a {kind} rule; it takes "
                                    + ", ".join(_RULE_KEYS[kind]))
        if kind == "when":
            if "then" not in fields:
                self.fail(item, "a 'when:' rule needs 'then: DI[N] ON|OFF'")
            output, value = self.signal_state(fields["when"][1], "DO", "when")
            inp, result = self.signal_state(fields["then"][1], "DI", "then")
            delay = self.time(fields["after"][1], "after", 0.0) if "after" in fields else 0.0
            reactions.append(Reaction(output, value, inp, result, delay, line))
            return
        if "every" not in fields:
            self.fail(item, f"a '{kind}:' rule needs 'every: TIME' (its period)")
        inp = self.signal(fields[kind][1], "DI", kind)
        every = self.time(fields["every"][1], "every", 0.0, low_open=True)
        start = self.time(fields["start"][1], "start", 0.0) if "start" in fields else 0.0
        width = 0.0
        if kind == "pulse":
            if "width" not in fields:
                self.fail(item, "a 'pulse:' rule needs 'width: TIME' (how long the input is ON)")
            width = self.time(fields["width"][1], "width", 0.0, low_open=True)
            if width >= every:
                self.fail(fields["width"][1], f"width {width:g} s must be shorter than every {every:g} s")
        periodic.append(Periodic(kind, inp, every, width, start, line))

    def check_conflicts(self, reactions: list, periodic: list) -> None:
        seen: dict[int, int] = {}
        for p in periodic:
            if p.input in seen:
                raise CellFileError(f"{self.path}:{p.line}: DI[{p.input}] is already driven by the "
                                    f"periodic rule at line {seen[p.input]}; keep one")
            seen[p.input] = p.line
        for r in reactions:
            if r.input in seen:
                raise CellFileError(f"{self.path}:{r.line}: DI[{r.input}] is driven by the periodic "
                                    f"rule at line {seen[r.input]}; a 'when:' rule cannot drive it too")


def parse_cell(text: str, path: str = "<cell>") -> CellFile:
    """Parse and validate a cell file's text; raises :class:`CellFileError` (``file:line: ...``)."""
    if len(text.encode("utf-8")) > MAX_BYTES:
        raise CellFileError(f"{path}:1: the cell file is larger than {MAX_BYTES // 1024} KiB; "
                            "a cell has 16 inputs, keep the file short")
    return _Parser(path).parse(text)


def load_cell_file(path: str | Path) -> CellFile:
    """Read and parse a cell file (see the module docstring)."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_BYTES:
            raise CellFileError(f"{path}:1: the cell file is larger than {MAX_BYTES // 1024} KiB; "
                                "a cell has 16 inputs, keep the file short")
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CellFileError(f"{path}: no such cell file; give an existing .yaml file to --cell") from None
    except IsADirectoryError:
        raise CellFileError(f"{path}: is a folder; give the cell file (.yaml) to --cell") from None
    except UnicodeDecodeError:
        raise CellFileError(f"{path}:1: not UTF-8 text; save the cell file as UTF-8") from None
    except OSError as exc:
        raise CellFileError(f"{path}: cannot read the cell file: {exc.strerror}") from None
    return parse_cell(text, str(path))


def default_cell_file(programs_dir: str | Path) -> Path | None:
    """``programs_dir/cell.yaml`` when it exists, else None."""
    candidate = Path(programs_dir) / DEFAULT_NAME
    return candidate if candidate.is_file() else None


# --- simulation -------------------------------------------------------------------------------


class CellSimulator:
    """The cell file's behaviour over controller time.

    :meth:`step` is called once per controller cycle with the present time [s] and outputs; it
    returns the input changes to apply now, ``[(index, value), ...]`` (1-based), in the order
    they happen. The first step reports the initial states and arms the periodic rules.
    """

    def __init__(self, cell: CellFile):
        self.cell = cell
        self._outputs: tuple[bool, ...] | None = None
        self._pending: list[tuple[float, int, int, bool]] = []   # (time, seq, input, value)
        self._seq = 0
        self._periodic_state: dict[int, bool] = {}
        self._initial = dict(cell.initial)

    @property
    def driven_inputs(self) -> tuple[int, ...]:
        return self.cell.driven_inputs

    def _periodic_value(self, p: Periodic, now: float) -> bool:
        if p.kind == "pulse":
            return now >= p.start - 1e-9 and ((now - p.start + 1e-9) % p.every) < p.width
        flips = math.floor((now - p.start + 1e-9) / p.every) if now >= p.start else 0
        return self._initial.get(p.input, False) ^ bool(flips % 2)

    def step(self, now: float, outputs: tuple[bool, ...]) -> list[tuple[int, bool]]:
        changes: list[tuple[int, bool]] = []
        if self._outputs is None:
            changes.extend(self.cell.initial)
            self._outputs = tuple(outputs)
            for p in self.cell.periodic:
                self._periodic_state[p.input] = value = self._periodic_value(p, now)
                changes.append((p.input, value))
            return changes
        previous, self._outputs = self._outputs, tuple(outputs)
        if previous != self._outputs:
            for r in self.cell.reactions:
                i = r.output - 1
                if i < len(outputs) and previous[i] != outputs[i] and bool(outputs[i]) == r.value:
                    self._seq += 1
                    heapq.heappush(self._pending, (now + r.delay, self._seq, r.input, r.result))
        while self._pending and self._pending[0][0] <= now + 1e-9:
            _, _, index, value = heapq.heappop(self._pending)
            changes.append((index, value))
        for p in self.cell.periodic:
            value = self._periodic_value(p, now)
            if value != self._periodic_state[p.input]:
                self._periodic_state[p.input] = value
                changes.append((p.input, value))
        return changes
