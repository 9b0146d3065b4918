"""Forward kinematics of the SR4C against the paper's Table 2, and the pose at q = 0 as it is."""

import numpy as np
import pytest
from sr4c_table2 import TABLE_2, pose_mm_deg

from controller.motion.rotations import rotation_angle

ROUNDING = np.radians(0.005)  # Table 2 prints joints to 0.01 deg


def test_q_zero_pose_is_350_0_645_flange_down(sr4c):
    """docs/robot.md's erratum: at q = 0 the flange is at (350, 0, 645) mm pointing down, not at the
    lemniscate centre (420, 0, 715); that pose is q = (0, 0, 0, 0, 90, 0), a wrist singularity."""
    T = sr4c.fk(np.zeros(6))
    np.testing.assert_allclose(T[:3, 3], [0.350, 0.0, 0.645], atol=1e-12)
    np.testing.assert_allclose(T[:3, 2], [0.0, 0.0, -1.0], atol=1e-12)
    centre = sr4c.fk(np.radians([0, 0, 0, 0, 90, 0]))
    np.testing.assert_allclose(centre[:3, 3], [0.420, 0.0, 0.715], atol=1e-12)
    branches = sr4c.ik_all(centre)
    b = np.argmin(np.abs(branches.q - np.radians([0, 0, 0, 0, 90, 0])).max(axis=1))
    assert branches.singular_wrist[b]


@pytest.mark.parametrize("name, cart, joints", TABLE_2, ids=[row[0] for row in TABLE_2])
def test_table2_fk_reproduces_cartesian_row(sr4c, name, cart, joints):
    q = np.radians(joints)
    T = sr4c.fk(q)
    target = pose_mm_deg(cart)
    dist = np.linalg.norm(T[:3, 3] - target[:3, 3])
    angle = np.degrees(rotation_angle(T[:3, :3], target[:3, :3]))
    if name == "P2":  # the paper's misprinted row (docs/robot.md): about 3 mm off
        assert dist < 5e-3
        return
    assert angle < 0.05
    if name == "P3":
        # 0.134 mm (0.102 mm in y): a little more than 0.1 mm, about what the 0.01 deg rounding
        # of the joint row can move the flange (sum of the Jacobian's linear column norms x
        # 0.005 deg = 0.131 mm).
        bound = np.linalg.norm(sr4c.jacobian(q)[:3], axis=0).sum() * ROUNDING
        assert dist < 1.05 * bound
        assert dist < 0.14e-3
    else:
        assert dist < 0.1e-3


@pytest.mark.parametrize("name, cart, joints", [r for r in TABLE_2 if r[0] != "P2"],
                         ids=[r[0] for r in TABLE_2 if r[0] != "P2"])
def test_table2_ik_all_lists_the_joint_row(sr4c, name, cart, joints):
    solutions = sr4c.ik_all(pose_mm_deg(cart)).solutions()
    assert solutions.shape[1] == 6 and len(solutions) >= 8
    gap = np.degrees(np.abs(solutions - np.radians(joints)).max(axis=1)).min()
    assert gap < 0.05, f"{name}: nearest solution is {gap:.4f} deg from the table's joints"


def test_fk_takes_one_or_n_joint_vectors(sr4c, random_joints):
    q = random_joints[:5]
    many = sr4c.fk(q)
    assert many.shape == (5, 4, 4)
    np.testing.assert_allclose(sr4c.fk(q[3]), many[3], atol=1e-15)
    with pytest.raises(ValueError, match=r"q must have shape \(6,\) or \(N, 6\), got \(5,\)"):
        sr4c.fk(np.zeros(5))


def test_fk_with_a_tool_moves_the_tcp_along_the_flange(sr4c):
    tool = np.eye(4)
    tool[2, 3] = 0.1
    q = np.radians(TABLE_2[0][2])
    flange = sr4c.fk(q)
    tcp = sr4c.fk(q, tool=tool)
    np.testing.assert_allclose(tcp[:3, 3], flange[:3, 3] + 0.1 * flange[:3, 2], atol=1e-15)
