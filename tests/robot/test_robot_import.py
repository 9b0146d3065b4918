"""``controller robot import / list / show``: an exported URDF comes back as the same robot file,
the closed form is detected, and a URDF from outside is checked like any hostile input."""

import dataclasses

import numpy as np
import pytest
import yaml

from controller.cli import main
from controller.motion.rotations import matrix_to_pose
from controller.robot import load_robot
from controller.robot.description import ROBOTS_DIR
from controller.robot.urdf import write_urdf

ARMS = sorted(p.stem for p in ROBOTS_DIR.glob("*.yaml"))
#: What a URDF's own elements carry (the rest travels in <robot_file_data>).
CARRIED = ("name", "min", "max", "max_velocity", "gear_ratio")


def assert_same(a, b, where="robot"):
    """Two parsed robot files equal in every field (numbers to 1e-9 relative), but the path."""
    if dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            if f.name != "source":
                assert_same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, (np.ndarray, float)):
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-12, err_msg=where)
    else:
        assert a == b, where


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("key", ARMS)
def test_import_of_the_exported_urdf_gives_back_the_robot_file(capsys, tmp_path, key):
    robot = load_robot(key)
    urdf = write_urdf(robot, tmp_path / f"{key}.urdf")
    out = tmp_path / "imported.yaml"
    code, _, err = run(capsys, "robot", "import", urdf, "--name", robot.name, "-o", out)
    assert code == 0, err
    assert f"wrote {out}: {robot.name}, {robot.ik_family.upper()} closed form" in err
    original = yaml.safe_load((ROBOTS_DIR / f"{key}.yaml").read_text())
    back = yaml.safe_load(out.read_text())
    assert back["name"] == original["name"]
    for row_a, row_b in zip(original["dh"], back["dh"]):     # the same numbers, as written
        assert row_b == pytest.approx(row_a, abs=1e-9)
    for ja, jb in zip(original["joints"], back["joints"]):
        for field in CARRIED:
            assert jb[field] == pytest.approx(ja[field], abs=1e-9) if field != "name" else jb[field] == ja[field]
        assert jb["drive"]["peak_torque"] == pytest.approx(ja["drive"]["peak_torque"], rel=1e-9)
        assert jb["link"]["mass"] == pytest.approx(ja["link"]["mass"], abs=1e-9)
        assert jb["link"]["com"] == pytest.approx(ja["link"]["com"], abs=1e-9)
        assert jb["link"]["inertia"] == pytest.approx(ja["link"]["inertia"], abs=1e-12)
    assert back["tool"] == pytest.approx(original["tool"], abs=1e-9)
    assert back["base"] == pytest.approx(original["base"], abs=1e-9)
    again = load_robot(out)
    assert_same(robot.description, again.description)       # every field: the same robot file
    assert (yaml.safe_load(out.read_text())["joints"][0].get("switches")
            == original["joints"][0].get("switches"))         # read by the drives from the file
    assert again.ik_family == robot.ik_family
    q = np.random.default_rng(1).uniform(robot.limits.lower, robot.limits.upper, (50, 6))
    np.testing.assert_allclose(again.fk(q), robot.fk(q), atol=1e-12)


def test_import_refuses_to_overwrite_and_names_the_file(capsys, tmp_path):
    urdf = write_urdf(load_robot("gp8"), tmp_path / "gp8.urdf")
    (tmp_path / "gp8.yaml").write_text("keep me")
    code, _, err = run(capsys, "robot", "import", urdf, "-o", tmp_path / "gp8.yaml")
    assert code != 0 and "exists: give --force" in err
    assert (tmp_path / "gp8.yaml").read_text() == "keep me"


def test_an_arm_outside_both_families_imports_with_the_numeric_ik(capsys, tmp_path):
    raw = yaml.safe_load((ROBOTS_DIR / "ur5e.yaml").read_text())
    raw["dh"][4]["a"] = 10.0
    odd = tmp_path / "odd.yaml"
    odd.write_text(yaml.safe_dump(raw))
    urdf = write_urdf(load_robot(odd), tmp_path / "odd.urdf")
    code, _, err = run(capsys, "robot", "import", urdf, "-o", tmp_path / "back.yaml")
    assert code == 0 and "numeric IK (Pinocchio, damped least squares): no closed form applies" in err
    assert "# IK: numeric IK" in (tmp_path / "back.yaml").read_text()
    robot = load_robot(tmp_path / "back.yaml")
    q = np.radians([10, -80, 70, -60, -80, 20])
    p = matrix_to_pose(robot.fk(q))
    pose = [f"{v:.9f}" for v in np.r_[p[:3] * 1e3, np.degrees(p[3:])]]
    near = [f"{v:.6f}" for v in np.degrees(q) + 1.0]
    code, out, _ = run(capsys, "ik", *pose, "--robot", tmp_path / "back.yaml", "--near", *near)
    assert code == 0 and out.startswith("1 solution (the numeric IK (Pinocchio, damped least squares)")
    got = np.array([float(v) for v in out.splitlines()[2].split()[1:]])
    np.testing.assert_allclose(got, np.degrees(q), atol=1e-3)


HEAD = '<?xml version="1.0"?>\n'


def urdf_text(joints: str, links: int = 7) -> str:
    body = "".join(f'<link name="l{i}"/>' for i in range(links))
    return f'{HEAD}<robot name="x">{body}{joints}</robot>'


def revolute(i, origin='xyz="0 0 0.1"', kind="revolute", axis="0 0 1", parent=None):
    parent = f"l{i - 1}" if parent is None else parent
    return (f'<joint name="j{i}" type="{kind}"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin {origin}/><axis xyz="{axis}"/>'
            '<limit lower="-1" upper="1" velocity="2" effort="10"/></joint>')


@pytest.mark.parametrize("text, message", [
    (HEAD + '<!DOCTYPE r [<!ENTITY a "aaaa">]><robot name="x"/>', "entity declarations are not accepted"),
    ("<robot", "not valid XML"),
    (HEAD + "<arm/>", "top element is <arm>, expected <robot>"),
    (urdf_text("".join(revolute(i) for i in range(1, 6)), links=6), "the chain has 5 moving joints"),
    (urdf_text("".join(revolute(i) for i in range(1, 6)) + revolute(6, kind="prismatic")),
     "joint 'j6': type 'prismatic'"),
    (urdf_text("".join(revolute(i) for i in range(1, 6)) + revolute(6, origin='xyz="0 nan 0"')),
     "joint 'j6' origin xyz: expected 3 finite numbers"),
    (urdf_text("".join(revolute(i) for i in range(1, 6)) + revolute(6, axis="0 0 0")),
     "joint 'j6' axis: must not be zero"),
    (urdf_text("".join(revolute(i) for i in range(1, 6)) + revolute(6, parent="l4")),
     "moving joints in more than one branch"),
    (urdf_text("".join(revolute(i) for i in range(1, 7)) + "<robot_file_data>{oops</robot_file_data>"),
     "robot_file_data: not valid JSON"),
    (urdf_text("".join(revolute(i) for i in range(1, 7)) + '<robot_file_data>{"joints": []}</robot_file_data>'),
     "robot_file_data: expected an object with six joint objects"),
])
def test_a_hostile_urdf_is_refused_saying_where(capsys, tmp_path, text, message):
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    code, _, err = run(capsys, "robot", "import", path, "-o", tmp_path / "out.yaml")
    assert code == 1 and message in err
    assert not (tmp_path / "out.yaml").exists()


def test_an_oversized_urdf_is_refused(capsys, tmp_path):
    path = tmp_path / "big.urdf"
    path.write_text(urdf_text("") + " " * 4_000_001)
    code, _, err = run(capsys, "robot", "import", path, "-o", tmp_path / "out.yaml")
    assert code == 1 and "larger than the 4000000-byte limit" in err


def test_robot_list_names_every_shipped_arm_with_its_ik(capsys):
    code, out, _ = run(capsys, "robot", "list")
    assert code == 0
    rows = {line.split()[0]: line for line in out.splitlines()[1:]}
    assert set(rows) == set(ARMS)
    assert " ur " in rows["ur5e"] and " opw " in rows["kr6_r700"] and "8 kg" in rows["gp8"]


def test_robot_show_prints_the_ik_limits_and_speeds(capsys):
    code, out, _ = run(capsys, "robot", "show", "tx2_60")
    assert code == 0
    assert "IK: OPW closed form: a1 0, a2 0, b 20, c1 375, c2 290, c3 310, c4 70 mm" in out
    assert "J5        -121.00    132.50        1065.0" in out
    assert "rated payload: 3.5 kg" in out
    code, _, err = run(capsys, "robot", "show", "nosuch")
    assert code == 1 and "no robot named 'nosuch'" in err
