"""The Pinocchio models (from DH, from the exported URDF), the Jacobian and the numeric IK."""

import numpy as np
import pinocchio as pin
import pytest
import yaml

from controller.errors import IKError, KinematicsError
from controller.robot.description import ROBOTS_DIR, parse_description
from controller.robot.ik_numeric import solve_dls, solve_pose
from controller.robot.opw import OPWArm
from controller.robot.model import RobotModel
from controller.robot.pinocchio_model import PinocchioArm
from controller.robot.urdf import robot_to_urdf, write_urdf


@pytest.fixture(scope="module")
def mounted():
    """The SR4C on a tilted, shifted base with a bent tool: every transform matters."""
    raw = yaml.safe_load((ROBOTS_DIR / "sr4c.yaml").read_text())
    raw["base"] = [100, -50, 200, 10, -5, 30]
    raw["tool"] = [20, 0, 150, 0, 30, 90]
    return RobotModel(parse_description(raw, "mounted.yaml"))


@pytest.mark.parametrize("robot_name", ["sr4c", "mounted"])
def test_fk_equals_pinocchio_dh_model_and_urdf_reload(request, sr4c, random_joints, tmp_path, robot_name):
    robot = sr4c if robot_name == "sr4c" else request.getfixturevalue("mounted")
    q = random_joints[:200]
    ours = robot.fk(q)
    np.testing.assert_allclose(robot.pinocchio.fk(q), ours, atol=1e-12)
    path = write_urdf(robot, tmp_path / "robot.urdf")
    model = pin.buildModelFromUrdf(str(path))  # Pinocchio's own parser
    assert model.nq == 6 and [model.names[i] for i in range(1, 7)] == list(robot.joint_names)
    np.testing.assert_allclose(model.lowerPositionLimit, robot.limits.lower)
    np.testing.assert_allclose(model.upperPositionLimit, robot.limits.upper)
    loaded = PinocchioArm(model, model.createData(), model.getFrameId("flange"), model.getFrameId("tcp"))
    np.testing.assert_allclose(loaded.fk(q), ours, atol=1e-12)
    # the same rigid bodies: masses, centres of mass and inertias, joint by joint
    ours_model = robot.pinocchio.model
    for i in range(1, 7):
        assert model.inertias[i].mass == pytest.approx(robot.joints[i - 1].link.mass)
        np.testing.assert_allclose(model.inertias[i].matrix(), ours_model.inertias[i].matrix(), atol=1e-12)
    assert pin.computeTotalMass(model) == pytest.approx(sum(j.link.mass for j in robot.joints))
    data, ours_data = model.createData(), ours_model.createData()
    for qi in q[:20]:
        np.testing.assert_allclose(pin.computeGeneralizedGravity(model, data, qi),
                                   pin.computeGeneralizedGravity(ours_model, ours_data, qi), atol=1e-9)


def test_urdf_links_have_inertial_and_visual_cylinders_along_the_links(sr4c):
    import xml.etree.ElementTree as ET

    root = ET.fromstring(robot_to_urdf(sr4c))
    links = {link.get("name"): link for link in root.findall("link")}
    for i, joint in enumerate(sr4c.joints, start=1):
        link = links[f"link{i}"]
        assert float(link.find("inertial/mass").get("value")) == pytest.approx(joint.link.mass)
        lengths = sorted(float(c.get("length")) for c in link.findall("visual/geometry/cylinder"))
        a, d = abs(sr4c.dh[i - 1, 0]), abs(sr4c.dh[i - 1, 2])
        for segment in (a, d):   # one cylinder per DH offset, of its length
            if segment > 0:
                assert any(abs(length - segment) < 1e-12 for length in lengths)
    # link 2 is the upper arm: a cylinder 315 mm long half-way along x, turned onto x
    upper = [v for v in links["link2"].findall("visual")
             if float(v.find("geometry/cylinder").get("length")) == pytest.approx(0.315)][0]
    assert upper.find("origin").get("xyz").split()[0] == "0.1575"


def test_urdf_text_loads_from_a_string_too(sr4c, random_joints):
    arm = PinocchioArm.from_urdf(robot_to_urdf(sr4c))
    np.testing.assert_allclose(arm.fk(random_joints[0]), sr4c.fk(random_joints[0]), atol=1e-12)


def test_jacobian_is_pinocchios_world_aligned_frame_jacobian(mounted, random_joints):
    q = random_joints[:50]
    J = mounted.jacobian(q)
    assert J.shape == (50, 6, 6)
    for qi, Ji in zip(q, J):
        np.testing.assert_allclose(Ji, mounted.pinocchio.jacobian(qi), atol=1e-12)
    np.testing.assert_allclose(mounted.jacobian(q[0]), J[0])


def test_jacobian_predicts_the_tcp_velocity(sr4c, random_joints):
    """Linear rows first (m/s), then angular (rad/s), in world axes: a finite difference agrees."""
    q, qd, h = random_joints[1], np.array([0.3, -0.2, 0.5, 1.0, -0.7, 0.4]), 1e-7
    T0, T1 = sr4c.fk(q - h * qd), sr4c.fk(q + h * qd)
    v = (T1[:3, 3] - T0[:3, 3]) / (2 * h)
    dR = (T1[:3, :3] - T0[:3, :3]) / (2 * h) @ sr4c.fk(q)[:3, :3].T
    w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
    np.testing.assert_allclose(sr4c.jacobian(q) @ qd, np.r_[v, w], atol=1e-6)


def test_manipulability_vanishes_at_the_wrist_singularity(sr4c):
    regular = sr4c.manipulability(np.radians([0, 0, 30, 0, 30, 0]))
    singular = sr4c.manipulability(np.radians([0, 0, 30, 0, 90, 0]))
    assert regular > 1e-3 and singular < 1e-12
    assert sr4c.manipulability(np.zeros((4, 6))).shape == (4,)


def test_numeric_ik_converges_to_the_closed_form_warm_started(sr4c, random_joints):
    rng = np.random.default_rng(11)
    iterations = []
    for q in random_joints[:100]:
        T = sr4c.fk(q)
        start = q + rng.normal(0, 0.05, 6)
        result = solve_dls(sr4c.pinocchio, T, start)
        assert result.converged and result.error < 1e-12
        iterations.append(result.iterations)
        q_num = solve_pose(sr4c, T, start)  # one of the closed form's solutions
        assert np.abs(sr4c.ik_all(T).solutions() - q_num).max(axis=1).min() < 1e-8
    assert np.median(iterations) <= 6


def test_numeric_ik_of_an_unreachable_pose_says_it_did_not_converge(sr4c):
    T = sr4c.fk(sr4c.home)
    T[0, 3] += 1.0
    with pytest.raises(IKError, match="numeric IK did not converge in 100 iterations") as info:
        solve_pose(sr4c, T, sr4c.home)
    assert info.value.reason == "no_convergence"


def test_an_arm_without_closed_form_falls_back_to_numeric_ik(random_joints):
    raw = yaml.safe_load((ROBOTS_DIR / "sr4c.yaml").read_text())
    raw["dh"][4]["a"] = 15  # a wrist offset: no longer a spherical wrist
    robot = RobotModel(parse_description(raw, "offset-wrist.yaml"))
    assert robot.closed_form is None
    with pytest.raises(KinematicsError, match=r"dh\[4\]\.a is 15 mm; the closed-form IK needs 0"):
        robot.ik_all(robot.fk(robot.home))
    q = random_joints[5]
    q_found = robot.ik_nearest(robot.fk(q), q + 0.03)
    np.testing.assert_allclose(robot.fk(q_found), robot.fk(q), atol=1e-10)


def test_closed_form_names_the_dh_entry_it_cannot_handle(sr4c):
    dh = sr4c.dh.copy()
    dh[1, 1] = np.radians(90)
    with pytest.raises(KinematicsError, match=r"dh\[1\]\.alpha is 90 deg; the closed-form IK needs 0 deg"):
        OPWArm.from_dh(dh)
