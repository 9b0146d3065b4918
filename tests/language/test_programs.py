"""The shipped programs: each checks clean, runs to its end and plans into a trajectory."""

from pathlib import Path

import numpy as np
import pytest

from controller.language import Interpreter, Motion, SetOutput, WaitInput, check_text
from controller.language.files import read_text
from controller.language.interpreter import dry_run
from controller.language.points import cart_to_matrix
from controller.planner import Planner

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
SHIPPED = sorted(PROGRAMS.glob("*.prg"))
TABLE2 = {  # docs/robot.md, Table 2: Cartesian (mm, deg)
    "P1": (420, 100, 715, 0, 0, 0), "P2": (420, 61.74, 750.4, 0, 11.25, -11.25),
    "P3": (420, 0, 715, 0, 22.52, -22.49), "P4": (420, -61.74, 679.6, 0, 33.78, -33.81),
    "P5": (420, -100, 715, 0, 44.96, -45.01), "P6": (420, -61.74, 750.4, 0, 56.19, -56.3),
    "P7": (420, 0, 715, 0, 67.52, -67.45), "P8": (420, 61.74, 679.6, 0, 78.72, -78.81),
    "P9": (420, 100, 715, 0, 90, -90)}


def test_the_four_kinds_of_program_are_shipped():
    assert {p.stem for p in SHIPPED} >= {"lemniscate", "pick_place", "palletise", "cell"}


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_program_checks_clean(path, robot, library):
    _, errors = check_text(read_text(path), str(path), robot, library)
    assert [str(e) for e in errors] == []


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_program_plans(path, robot, library):
    actions = dry_run(Interpreter(library.load(path.stem), robot, library))
    requests = [a.request for a in actions if isinstance(a, Motion)]
    trajectory = Planner(robot, period=0.004).plan(requests, robot.home)
    assert trajectory.t[-1] > 0.5
    assert np.all(robot.limits.within(trajectory.q))
    # The trajectory ends where the program's last move goes.
    last = requests[-1]
    target = last.points[-1] if hasattr(last, "points") else last.target
    end = robot.fk(trajectory.q[-1], tool=last.tool)
    goal = target.pose if hasattr(target, "pose") else robot.fk(target.q, tool=last.tool)
    assert np.linalg.norm(end[:3, 3] - goal[:3, 3]) < 1e-4


def test_lemniscate_goes_through_table_2_in_one_spline(robot, library):
    program = library.load("lemniscate")
    for name, cart in TABLE2.items():
        assert program.points[name].cart == list(cart)
    assert program.points["P2"].joint is None           # the misprinted row is left out
    moves = [a.request for a in dry_run(Interpreter(program, robot, library))
             if isinstance(a, Motion)]
    spline = moves[1]
    assert [p.name for p in spline.points] == list(TABLE2)
    for p in spline.points:
        np.testing.assert_allclose(p.pose, cart_to_matrix(TABLE2[p.name]), atol=1e-12)
    assert spline.speed == pytest.approx(0.1) and spline.zone.fine


def test_pick_place_waits_for_inputs_and_blends(robot, library):
    actions = dry_run(Interpreter(library.load("pick_place"), robot, library))
    waits = [a for a in actions if isinstance(a, WaitInput)]
    assert {w.text for w in waits} == {"DI[1]=ON", "DI[2]=ON"}
    assert all(w.timeout is not None for w in waits)
    zones = {round(a.request.zone.radius, 4) for a in actions if isinstance(a, Motion)}
    assert {0.0, 0.02, 0.03} <= zones
    grips = [a.value for a in actions if isinstance(a, SetOutput) and a.index == 1]
    assert grips == [True, False] * 3                   # three cycles of close / open


def test_palletise_visits_every_place_of_the_grid(robot, library):
    actions = dry_run(Interpreter(library.load("palletise"), robot, library))
    places = [a.request.target.pose[:3, 3] for a in actions
              if isinstance(a, Motion) and a.request.zone.fine and a.source.line == 19]
    assert len(places) == 12
    pallet = np.array([300, -100, 150]) * 1e-3
    grid = {(round((p[0] - pallet[0]) * 1e3), round((p[1] - pallet[1]) * 1e3)) for p in places}
    assert grid == {(60 * r, 45 * c) for r in range(3) for c in range(4)}


def test_cell_calls_the_other_programs(robot, library):
    interp = Interpreter(library.load("cell"), robot, library)
    files = set()
    while (a := interp.next()) is not None:
        files.add(Path(interp.stack[-1].file).stem)
        if isinstance(a, Motion):
            assert a.request.velocity if hasattr(a.request, "velocity") else a.request.speed
    assert files == {"cell", "pick_place", "palletise"}


def test_the_example_of_the_language_reference_checks_clean(robot, tmp_path):
    import re

    doc = (Path(__file__).resolve().parents[2] / "controller" / "language" / "LANGUAGE.md")
    example = re.search(r"```\n(; pick\.prg\n.*?)```", doc.read_text(encoding="utf-8"), re.S)
    _, errors = check_text(example.group(1), str(tmp_path / "pick.prg"), robot)
    assert [str(e) for e in errors] == []
