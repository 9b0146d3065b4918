"""Every shipped arm: its file loads, its closed form is the one its geometry calls for with the
published parameters, FK equals Pinocchio's on the arm's own URDF, and ik(fk(q)) gives q back."""

import numpy as np
import pinocchio as pin
import pytest

from controller.robot import load_robot
from controller.robot.urdf import robot_to_urdf

ARMS = ["sr4c", "kr6_r700", "irb120", "irb2400_10", "lrmate200id7l", "gp8", "tx2_60", "ur5e"]

# Published OPW lengths (mm): opw_kinematics / py-opw-kinematics parameter sets, the ROS-Industrial
# URDFs (LR Mate 200iD/7L, GP8, TX2-60) and the seed paper (SR4C) -- the facts the files carry.
PUBLISHED_OPW = {
    "kr6_r700": dict(a1=25, a2=-35, b=0, c1=400, c2=315, c3=365, c4=80),
    "irb120": dict(a1=0, a2=-70, b=0, c1=290, c2=270, c3=302, c4=72),
    "irb2400_10": dict(a1=100, a2=-135, b=0, c1=615, c2=705, c3=755, c4=85),
    "lrmate200id7l": dict(a1=50, a2=-35, b=0, c1=330, c2=440, c3=420, c4=80),
    "gp8": dict(a1=40, a2=-40, b=0, c1=330, c2=345, c3=340, c4=80),
    "tx2_60": dict(a1=0, a2=0, b=20, c1=375, c2=290, c3=310, c4=70),
    "sr4c": dict(a1=40, a2=-70, b=0, c1=330, c2=315, c3=310, c4=70),
}


@pytest.fixture(scope="module", params=ARMS)
def arm(request):
    return load_robot(request.param), request.param


def seeded_joints(robot, n, seed=28):
    return np.random.default_rng(seed).uniform(robot.limits.lower, robot.limits.upper, size=(n, 6))


def test_each_arm_has_the_closed_form_of_its_class(arm):
    robot, key = arm
    if key == "ur5e":
        assert robot.ik_family == "ur"
        cf = robot.closed_form
        got = np.array([cf.d1, cf.a2, cf.a3, cf.lateral, cf.d5, cf.d6]) * 1e3
        np.testing.assert_allclose(got, [162.5, -425, -392.2, 133.3, 99.7, 99.6], atol=1e-9)
        return
    assert robot.ik_family == "opw", robot.closed_form_problem
    p = robot.closed_form.params
    for name, value in PUBLISHED_OPW[key].items():
        assert getattr(p, name) * 1e3 == pytest.approx(value, abs=1e-9), name
    assert robot.description.rated_payload is not None or key == "sr4c"


def test_fk_equals_pinocchio_on_the_arms_own_urdf(arm):
    robot, _ = arm
    model = pin.buildModelFromXML(robot_to_urdf(robot))
    data = model.createData()
    tcp = model.getFrameId("tcp")
    q = seeded_joints(robot, 300)
    ours = robot.fk(q)
    for qi, T in zip(q, ours):
        pin.framesForwardKinematics(model, data, qi)
        theirs = data.oMf[tcp].homogeneous
        assert np.abs(theirs[:3, 3] - T[:3, 3]).max() <= 1e-9
        assert np.abs(theirs[:3, :3] - T[:3, :3]).max() <= 1e-9


def test_ik_of_fk_recovers_q_on_its_branch(arm):
    robot, _ = arm
    q = seeded_joints(robot, 2000, seed=4)
    T = robot.fk(q)
    sol = robot.ik_all(T)
    b = robot.branch_of(q)
    got = robot.nearest_turns(sol.q[np.arange(len(q)), b], q)
    gap = np.abs((got - q + np.pi) % (2 * np.pi) - np.pi).max(axis=1)
    tight = robot.ik_all(T, wrist_tol=1e-6, elbow_tol=1e-6, shoulder_tol=1e-6)
    regular = ~tight.singular[np.arange(len(q)), b]
    assert regular.sum() >= 1990
    assert gap[regular].max() <= 1e-9
    assert sol.reachable[np.arange(len(q)), b].all()
    # every reachable branch's answer is a solution of the pose
    n, k = np.nonzero(sol.reachable)
    F = robot.fk(sol.q[n, k])
    assert np.abs(F[:, :3, 3] - T[n, :3, 3]).max() <= 1e-9
    assert np.abs(F[:, :3, :3] - T[n, :3, :3]).max() <= 1e-9


def test_ik_nearest_finds_the_joints_it_started_near(arm):
    robot, _ = arm
    for qi in seeded_joints(robot, 20, seed=9):
        got = robot.ik_nearest(robot.fk(qi), qi + 0.01)
        assert np.abs(got - qi).max() <= 1e-6


def test_an_arm_outside_both_families_says_it_uses_the_numeric_ik():
    import yaml

    from controller.robot.description import ROBOTS_DIR, parse_description
    from controller.robot.model import RobotModel

    raw = yaml.safe_load((ROBOTS_DIR / "ur5e.yaml").read_text())
    raw["dh"][3]["a"] = 12.0  # a wrist offset UR arms do not have
    robot = RobotModel(parse_description(raw, "odd.yaml"))
    assert robot.ik_family == "numeric"
    assert robot.ik_description.startswith("numeric IK")
    assert "UR: dh[3].a is 12 mm" in robot.ik_description
    q = np.radians([10, -80, 70, -60, -80, 20])
    got = robot.ik_nearest(robot.fk(q), q + 0.02)
    np.testing.assert_allclose(robot.fk(got), robot.fk(q), atol=1e-10)


def test_one_ur_pose_takes_a_plain_float_path_with_the_batch_answers():
    """ik_all of one (4, 4) pose runs a plain-float copy of the batch maths: same results,
    regular, singular (wrist, elbow, shoulder) and unreachable poses alike."""
    robot = load_robot("ur5e")
    q = seeded_joints(robot, 300, seed=12)
    q[0, 4] = 0.0                                        # wrist singular: joint 6 parallel to 2-4
    q[1, 2] = 0.0                                        # elbow stretched
    T = robot.fk(q)
    T[2, :3, 3] *= 0.05                                  # inside the sideways-offset cylinder
    T[3, :3, 3] = [3.0, 0.0, 0.5]                        # out of reach
    q_ref = q + 0.1
    batch = robot.ik_all(T, q_ref=q_ref)
    for i in range(len(q)):
        one = robot.ik_all(T[i], q_ref=q_ref[i])
        diff = (one.q - batch.q[i] + np.pi) % (2 * np.pi) - np.pi
        assert np.abs(diff).max() <= 1e-12, f"pose {i}"
        for flag in ("reachable", "singular_wrist", "singular_elbow", "singular_shoulder"):
            np.testing.assert_array_equal(getattr(one, flag), getattr(batch, flag)[i], err_msg=f"{flag} {i}")
    assert batch.singular_wrist[0].any() and batch.singular_elbow[1].any()
    assert not batch.reachable[2].any() and not batch.reachable[3].any()
