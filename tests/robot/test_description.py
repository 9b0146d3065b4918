"""Robot files: the shipped SR4C loads; bad files report every problem with its key."""

import math

import numpy as np
import pytest
import yaml

from controller.errors import RobotFileError
from controller.robot import load_robot
from controller.robot.description import ROBOTS_DIR, parse_description


def sr4c_raw() -> dict:
    return yaml.safe_load((ROBOTS_DIR / "sr4c.yaml").read_text())


def test_sr4c_loads_in_si_units():
    robot = load_robot("sr4c")
    assert robot.name == "SR4C"
    assert robot.dh[0, 0] == pytest.approx(0.040)
    assert robot.dh[1, 3] == pytest.approx(math.pi / 2)
    assert np.degrees(robot.limits.lower[1]) == pytest.approx(-130)
    assert np.degrees(robot.limits.upper[2]) == pytest.approx(160)
    assert robot.joints[0].encoder_increments == 131072
    link2 = robot.joints[1].link   # the upper arm: 4.5 kg, centre of mass in mm → m
    assert link2.mass == pytest.approx(4.5)
    np.testing.assert_allclose(link2.com, [-0.160, 0, 0.020])
    assert link2.inertia.shape == (3, 3) and np.allclose(link2.inertia, link2.inertia.T)
    assert robot.joints[1].friction.coulomb == pytest.approx(6.0)
    assert 0 < robot.joints[1].gear_efficiency <= 1


def test_unknown_robot_name_lists_the_shipped_ones():
    with pytest.raises(RobotFileError, match="no robot named 'nosuch'.*sr4c"):
        load_robot("nosuch")


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(RobotFileError, match="file not found"):
        load_robot(tmp_path / "absent.yaml")


@pytest.mark.parametrize(
    "mutate, expected",
    [
        (lambda r: r.pop("dh"), "dh: missing key"),
        (lambda r: r["joints"].pop(), "joints: wrong number of joints: 5 entries, expected 6"),
        (lambda r: r["joints"][1].update(min=100), "joints[1].min: min (100) must be less than max (80)"),
        (lambda r: r["joints"][2].update(max_velocity=0), "joints[2].max_velocity: must be positive, got 0"),
        (lambda r: r["joints"][3].update(max_jerk=-5), "joints[3].max_jerk: must be positive, got -5"),
        (lambda r: r["dh"][4].update(a="ten"), "dh[4].a: bad number 'ten'"),
        (lambda r: r["joints"][0].pop("gear_ratio"), "joints[0].gear_ratio: missing key"),
        (lambda r: r.update(home=[0, 0, 0]), "home: expected a list of 6 numbers"),
        (lambda r: r.update(home=[0, 0, 0, 0, -90, 0]), "home[4]: -90 deg is outside J5's limits [-30, 200]"),
        (lambda r: r["joints"][1].pop("link"), "joints[1].link: missing key"),
        (lambda r: r["joints"][1]["link"].update(mass=-2), "joints[1].link.mass: must be positive, got -2"),
        (lambda r: r["joints"][2]["link"].update(com=[0, 0]), "joints[2].link.com: expected a list of 3 numbers"),
        (lambda r: r["joints"][3]["link"].update(inertia=[0.001, 0.001, 0.01, 0, 0, 0]),
         "joints[3].link.inertia: not a physical inertia tensor"),
        (lambda r: r["joints"][4]["link"]["inertia"].__setitem__(2, "x"), "joints[4].link.inertia[2]: bad number 'x'"),
        (lambda r: r["joints"][0]["friction"].update(coulomb=-1), "joints[0].friction.coulomb: must be zero or positive, got -1"),
        (lambda r: r["joints"][5].pop("friction"), "joints[5].friction: missing key"),
        (lambda r: r["joints"][2].update(gear_efficiency=1.2), "joints[2].gear_efficiency: must be in (0, 1], got 1.2"),
    ],
)
def test_bad_robot_file_names_key_and_reason(mutate, expected):
    raw = sr4c_raw()
    mutate(raw)
    with pytest.raises(RobotFileError) as info:
        parse_description(raw, "bad.yaml")
    assert expected in str(info.value)
    assert str(info.value).startswith("bad.yaml: invalid robot file")


def test_all_problems_are_reported_at_once():
    raw = sr4c_raw()
    raw["joints"][0]["max_velocity"] = 0
    raw["joints"][5]["min"] = 400
    raw.pop("tool")
    with pytest.raises(RobotFileError) as info:
        parse_description(raw, "bad.yaml")
    assert len(info.value.problems) == 3
