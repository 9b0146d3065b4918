"""``controller fk``, ``controller ik`` and ``controller robot urdf`` as a person types them."""

import numpy as np
import pinocchio as pin

from controller.cli import main
from controller.robot import load_robot


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_fk_prints_the_pose_in_mm_and_degrees(capsys):
    code, out, _ = run(capsys, "fk", "-166.61", "29.83", "129.9", "0", "20.27", "-103.39")
    assert code == 0
    assert "420.006    99.982   714.997" in out


def test_ik_prints_every_solution_with_its_configuration(capsys):
    code, out, _ = run(capsys, "ik", "420", "100", "715", "0", "0", "0",
                       "--near", "-166.61", "29.83", "129.9", "0", "20.27", "-103.39")
    assert code == 0
    lines = out.splitlines()
    assert lines[0].startswith("18 solution(s) within limits; * = nearest to (-166.61, 29.83")
    rows = [line for line in lines[2:] if line.strip()]
    assert len(rows) == 18
    best = [line for line in rows if line.startswith("*")]
    assert len(best) == 1
    assert "-166.608    29.830   129.900     0.000    20.270  -103.392   back up flip" in best[0]
    assert {line.split()[-2] for line in rows} == {"up", "down"}


def test_ik_flags_a_wrist_singular_solution(capsys):
    code, out, _ = run(capsys, "ik", "420", "0", "715", "-90", "0", "-90", "--near", "0", "0", "0", "0", "90", "0")
    assert code == 0
    star = [line for line in out.splitlines() if line.startswith("*")][0]
    assert "wrist-singular" in star
    assert "90.000" in star


def test_ik_of_an_unreachable_pose_exits_1_and_says_why(capsys):
    code, out, err = run(capsys, "ik", "1500", "0", "700", "0", "0", "0")
    assert code == 1 and out == ""
    assert "controller ik: error: pose (1500.00, 0.00, 700.00, 0.00, 0.00, 0.00) mm/deg is out of reach" in err


def test_ik_names_the_blocking_joint(capsys):
    T = load_robot("sr4c").fk(np.radians([0, -150, 0, 0, 30, 0]))
    from controller.motion.rotations import matrix_to_pose

    pose = matrix_to_pose(T)
    args = [f"{v:.6f}" for v in np.r_[pose[:3] * 1e3, np.degrees(pose[3:])]]
    code, _, err = run(capsys, "ik", *args)
    assert code == 1
    assert "J2 = -150.00 deg, outside its limits [-130, 80] deg" in err


def test_robot_urdf_writes_a_file_pinocchio_reads(capsys, tmp_path):
    path = tmp_path / "sr4c.urdf"
    code, out, err = run(capsys, "robot", "urdf", "sr4c", "-o", str(path))
    assert code == 0 and f"wrote {path}" in err
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = np.radians([-166.61, 29.83, 129.9, 0, 20.27, -103.39])
    pin.framesForwardKinematics(model, data, q)
    np.testing.assert_allclose(data.oMf[model.getFrameId("tcp")].translation, [0.420006, 0.099982, 0.714997],
                               atol=1e-6)
    code, out, _ = run(capsys, "robot", "urdf")
    assert code == 0 and out == path.read_text()


def test_unknown_robot_is_an_error_not_a_traceback(capsys):
    code, _, err = run(capsys, "ik", "420", "0", "715", "0", "0", "0", "--robot", "nosuch")
    assert code == 1 and "no robot named 'nosuch'" in err
