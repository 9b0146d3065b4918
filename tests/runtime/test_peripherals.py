"""The cell file (simulated peripherals): its format, its errors, its simulation on controller time."""

from pathlib import Path

import pytest

from controller.errors import CellFileError
from controller.runtime.kernel.digital_io import VirtualIO
from controller.runtime.kernel.peripherals import CellSimulator, load_cell_file, parse_cell

ROOT = Path(__file__).resolve().parents[2]

CELL = """\
initial:
  DI[5]: ON
rules:
  - when: DO[1] ON
    then: DI[2] ON
    after: 0.4s
  - when: DO[1] OFF
    then: DI[2] OFF
    after: 100ms
  - pulse: DI[1]
    every: 2s
    width: 0.5s
    start: 1
  - toggle: DI[5]
    every: 3s
"""

OFF16 = (False,) * 16


def _outputs(*on: int) -> tuple[bool, ...]:
    return tuple(i + 1 in on for i in range(16))


def _run(sim: CellSimulator, schedule: dict[float, tuple], end: float, dt: float = 0.004):
    """Step ``sim`` every ``dt`` up to ``end``; outputs change at the times of ``schedule``;
    returns the inputs after each step (as a dict time -> 16 inputs)."""
    inputs = [False] * 16
    outputs = OFF16
    history = {}
    for k in range(int(round(end / dt)) + 1):
        now = k * dt
        for t, out in schedule.items():
            if abs(now - t) < dt / 2:
                outputs = out
        for index, value in sim.step(now, outputs):
            inputs[index - 1] = value
        history[round(now, 6)] = tuple(inputs)
    return history


def test_the_example_parses_into_rules_with_their_lines():
    cell = parse_cell(CELL, "cell.yaml")
    assert cell.initial == ((5, True),)
    assert [(r.output, r.value, r.input, r.result, r.delay, r.line) for r in cell.reactions] == [
        (1, True, 2, True, 0.4, 4), (1, False, 2, False, 0.1, 7)]
    assert [(p.kind, p.input, p.every, p.width, p.start) for p in cell.periodic] == [
        ("pulse", 1, 2.0, 0.5, 1.0), ("toggle", 5, 3.0, 0.0, 0.0)]
    assert cell.driven_inputs == (1, 2, 5)


def test_an_output_edge_sets_its_input_after_the_delay_and_periodic_inputs_follow_time():
    sim = CellSimulator(parse_cell(CELL, "cell.yaml"))
    h = _run(sim, {1.0: _outputs(1), 2.0: OFF16}, end=7.0)
    di = lambda t, i: h[round(t, 6)][i - 1]  # noqa: E731
    assert not di(1.396, 2) and di(1.4, 2) and di(1.996, 2)       # ON 0.4 s after DO[1] ON
    assert di(2.096, 2) and not di(2.1, 2)                        # OFF 0.1 s after DO[1] OFF
    assert not di(0.996, 1) and di(1.0, 1) and di(1.496, 1) and not di(1.5, 1)   # pulse at 1 s
    assert di(3.0, 1) and not di(3.5, 1) and di(5.2, 1)           # ... and every 2 s after
    assert di(0.0, 5) and di(2.996, 5) and not di(3.0, 5) and di(6.0, 5)   # toggles every 3 s
    # the same outputs at the same times give the same inputs
    assert _run(CellSimulator(parse_cell(CELL, "cell.yaml")), {1.0: _outputs(1), 2.0: OFF16}, 7.0) == h


def test_virtual_io_applies_the_cell_on_tick_and_says_which_inputs_it_drives():
    io = VirtualIO()
    assert io.driven_inputs == ()
    io.attach(parse_cell(CELL, "cell.yaml"))
    assert io.driven_inputs == (1, 2, 5)
    io.tick(0.0)
    assert io.input(5) and not io.input(2)
    io.set_output(1, True)
    io.tick(0.2)                # the edge is seen here: DI[2] follows at 0.6 s
    io.tick(0.5)
    assert not io.input(2)
    io.tick(0.6)
    assert io.input(2)
    io.attach(None)
    assert io.driven_inputs == ()


@pytest.mark.parametrize("text, message", [
    ("rules:\n  - when: DO[1] ON\n    then: DI[2] ON\n    after: nan\n",
     "cell.yaml:4: after: nan is out of range; give a finite time at least 0 s and at most 3600 s"),
    ("rules:\n  - when: DO[1] ON\n    then: DI[2] ON\n    after: 1e9s\n",
     "cell.yaml:4: after: 1e9s is out of range"),
    ("rules:\n  - when: DO[1] ON\n    then: DI[2] ON\n    after: soon\n",
     "cell.yaml:4: after: 'soon' is not a time; write seconds (0.4 or 0.4s) or milliseconds (400ms)"),
    ("rules:\n  - when: DO[17] ON\n    then: DI[2] ON\n",
     "cell.yaml:2: DO[17] does not exist: use an index from 1 to 16"),
    ("rules:\n  - when: DI[1] ON\n    then: DI[2] ON\n",
     "cell.yaml:2: when: 'DI[1] ON' is not 'DO[N] ON|OFF'; write e.g. DO[1] ON"),
    ("rules:\n  - when: DO[1] HIGH\n    then: DI[2] ON\n",
     "cell.yaml:2: when: 'HIGH' is not a state; write ON or OFF"),
    ("rules:\n  - when: DO[1] ON\n", "cell.yaml:2: a 'when:' rule needs 'then: DI[N] ON|OFF'"),
    ("rules:\n  - when: DO[1] ON\n    then: DI[2] ON\n    every: 2s\n",
     "cell.yaml:4: unknown key 'every' in a when rule; it takes when, then, after"),
    ("rules:\n  - pulse: DI[1]\n    every: 1s\n    width: 1s\n",
     "cell.yaml:4: width 1 s must be shorter than every 1 s"),
    ("rules:\n  - toggle: DI[1]\n    every: 0s\n",
     "cell.yaml:3: every: 0s is out of range; give a finite time above 0 s"),
    ("rules:\n  - toggle: DI[1]\n    every: 1s\n  - when: DO[1] ON\n    then: DI[1] OFF\n",
     "cell.yaml:4: DI[1] is driven by the periodic rule at line 2; a 'when:' rule cannot drive it too"),
    ("rules:\n  - toggle: DI[1]\n    every: 1s\n  - pulse: DI[1]\n    every: 2s\n    width: 1s\n",
     "cell.yaml:4: DI[1] is already driven by the periodic rule at line 2; keep one"),
    ("rules:\n  - {}\n", "cell.yaml:2: each rule needs exactly one of 'when:'"),
    ("inputs:\n  DI[1]: ON\n", "cell.yaml:1: unknown key 'inputs'; a cell file has 'initial:', 'rules:' and 'plant:'"),
    ("initial:\n  DI[1]: ON\n  DI[1]: OFF\n", "cell.yaml:3: 'DI[1]' appears twice in initial; keep one"),
    ("rules: [\n", "cell.yaml:2: not valid YAML"),
    ("rules: 3\n", "cell.yaml:1: rules must be a list"),
])
def test_every_error_names_the_line_and_what_to_write(text, message):
    with pytest.raises(CellFileError) as err:
        parse_cell(text, "cell.yaml")
    assert str(err.value).startswith(message)


def test_size_limits_and_a_missing_file(tmp_path):
    with pytest.raises(CellFileError, match="larger than 64 KiB"):
        parse_cell("#" * 70_000, "big.yaml")
    many = "rules:\n" + "".join(f"  - when: DO[1] ON\n    then: DI[2] ON\n" for _ in range(257))
    with pytest.raises(CellFileError, match=r"big.yaml:\d+: more than 256 rules"):
        parse_cell(many, "big.yaml")
    with pytest.raises(CellFileError, match="big.yaml:1: .*nested deeper than 16 levels"):
        parse_cell("[" * 30_000 + "]" * 30_000, "big.yaml")
    with pytest.raises(CellFileError, match="no such cell file"):
        load_cell_file(tmp_path / "none.yaml")


def test_the_shipped_cell_file_is_valid():
    cell = load_cell_file(ROOT / "programs" / "cell.yaml")
    assert cell.driven_inputs == (1, 2, 3)


def test_the_cabinet_ticks_the_cell_each_cycle_and_reports_the_driven_inputs(tmp_path):
    import os

    from controller.runtime import VirtualController
    from pendant.snapshot import Snapshot

    cell = tmp_path / "cell.yaml"
    cell.write_text(CELL)
    with VirtualController(clock="lockstep", programs_dir=ROOT / "programs", cell_file=cell,
                           channel=f"cell-test-{os.getpid()}") as cabinet:
        snap = cabinet.snapshot()
        assert snap["driven_inputs"] == [1, 2, 5]
        assert Snapshot.from_event(snap).driven_inputs == (1, 2, 5)
        cabinet.advance(0.1)
        assert cabinet.kernel.io.input(5)                      # initial state applied
        t_set = cabinet.time
        cabinet.kernel.io.set_output(1, True)                  # as SET DO[1]=ON does
        cabinet.advance(0.35)
        assert not cabinet.kernel.io.input(2)
        cabinet.advance(0.1)
        assert cabinet.kernel.io.input(2) and cabinet.time - t_set >= 0.4
        cabinet.run_until(lambda: cabinet.kernel.io.input(1), timeout=2.0)
        assert cabinet.kernel.io.input(1) and 1.0 - 1e-6 <= cabinet.time % 2.0 < 1.5   # the pulse at 1 s (+2k)
