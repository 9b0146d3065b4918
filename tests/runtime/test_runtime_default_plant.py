"""Every emulated cell carries the arm's weight unless told otherwise: ``controller run``,
``controller serve`` and the pendant's cabinet report the gravity torque at rest (against
Pinocchio's own URDF model of the exported arm); ``--plant inertia`` gives the old plant."""

from __future__ import annotations

import re
import time

import numpy as np
import pinocchio as pin
import pytest

from controller.cli import main
from controller.robot import load_robot
from controller.robot.urdf import robot_to_urdf

POSE_DEG = (20, -50, 40, 10, 60, 0)
PROGRAM = f"""PROGRAM rest
  MOVJ P VJ=40% FINE
END
POINTS
  P = JOINT({", ".join(map(str, POSE_DEG))})
"""


@pytest.fixture(scope="module")
def urdf_gravity():
    model = pin.buildModelFromXML(robot_to_urdf(load_robot("sr4c")))
    return pin.computeGeneralizedGravity(model, model.createData(), np.radians(POSE_DEG))


def holding(text: str) -> np.ndarray:
    line = next(x for x in text.splitlines() if x.startswith("holding torque"))
    return np.array([float(v) for v in re.findall(r"J\d (-?\d+\.\d+)", line)])


def check_weight(reported: np.ndarray, gravity: np.ndarray) -> None:
    big = np.abs(gravity) > 5.0                 # J2, J3 (tens of N m) within 2 %
    assert big.sum() >= 2
    np.testing.assert_allclose(reported[big], gravity[big], rtol=0.02)
    np.testing.assert_allclose(reported[~big], gravity[~big], atol=0.15)   # the wrist: small


def test_run_with_no_option_carries_the_arms_weight_and_inertia_gives_the_old_plant(tmp_path, capsys, urdf_gravity):
    (tmp_path / "rest.prg").write_text(PROGRAM, encoding="utf-8")
    assert main(["run", str(tmp_path / "rest.prg")]) == 0
    out = capsys.readouterr().out
    assert "plant            dynamics" in out
    check_weight(holding(out), urdf_gravity)
    assert main(["run", str(tmp_path / "rest.prg"), "--plant", "inertia"]) == 0
    out = capsys.readouterr().out
    assert "plant            inertia" in out
    np.testing.assert_allclose(holding(out), 0.0, atol=0.05)        # no gravity to carry


def test_the_cell_file_chooses_the_plant_and_a_bad_one_is_named(tmp_path, capsys):
    (tmp_path / "rest.prg").write_text(PROGRAM, encoding="utf-8")
    (tmp_path / "cell.yaml").write_text("plant: inertia\n", encoding="utf-8")
    assert main(["run", str(tmp_path / "rest.prg")]) == 0
    assert "plant            inertia" in capsys.readouterr().out
    assert main(["run", str(tmp_path / "rest.prg"), "--plant", "dynamics"]) == 0   # the option wins
    assert "plant            dynamics" in capsys.readouterr().out
    (tmp_path / "cell.yaml").write_text("initial:\n  DI[1]: ON\nplant: springs\n", encoding="utf-8")
    assert main(["run", str(tmp_path / "rest.prg")]) != 0
    assert "cell.yaml:3: plant: 'springs' is not a plant" in capsys.readouterr().err


def test_serve_and_the_pendants_cabinet_carry_the_arms_weight(tmp_path, urdf_gravity):
    """The pendant with no option starts ``controller serve`` with no option (pendant.processes)."""
    from pendant.processes import start_cabinet

    (tmp_path / "rest.prg").write_text(PROGRAM, encoding="utf-8")
    _, connection = start_cabinet(programs=str(tmp_path))
    try:
        for name, args in (("take_control", {}), ("servo_on", {}), ("set_mode", {"mode": "AUTO"}),
                           ("load_program", {"program": "rest"}), ("run", {})):
            reply = connection.command(name, **args)
            assert reply.ok, (name, reply.error)
        deadline = time.monotonic() + 60
        state = {}
        while time.monotonic() < deadline:
            state = connection.command("get_state").data
            if state.get("program_state") == "done" and max(map(abs, state["joint_velocities"])) < 0.01:
                break
            time.sleep(0.2)
        assert state.get("program_state") == "done", state
        joints = load_robot("sr4c").joints
        reported = np.array([d["torque"] / 100.0 * j.drive.rated_torque * j.gear_ratio
                             for d, j in zip(state["drives"], joints)])
        check_weight(reported, urdf_gravity)
    finally:
        connection.close()
