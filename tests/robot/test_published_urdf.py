"""The published ROS-Industrial URDFs' kinematics (joint origins, axes, limits: facts from
motoman_gp8_support gp8_macro.xacro, fanuc_lrmate200id_support lrmate200id7l_macro.xacro and
staubli_experimental tx2_60_support tx2_60_macro.xacro): Pinocchio on that chain gives our FK
at ``tool0``, and importing it finds the arm's OPW closed form."""

import math

import numpy as np
import pinocchio as pin
import pytest

from controller.robot import load_robot
from controller.robot.urdf_import import import_urdf

R = math.radians
#: Per arm: the six joints (origin xyz, axis, lower, upper [deg], velocity [deg/s]) and the
#: fixed joints from link 6 to tool0 (xyz, rpy).
PUBLISHED = {
    "gp8": ([((0, 0, .330), (0, 0, 1), -170, 170, 455), ((.040, 0, 0), (0, 1, 0), -65, 145, 385),
             ((0, 0, .345), (0, -1, 0), -70, 190, 520), ((.340, 0, .040), (-1, 0, 0), -190, 190, 550),
             ((0, 0, 0), (0, -1, 0), -135, 135, 550), ((0, 0, 0), (-1, 0, 0), -360, 360, 1000)],
            [((.080, 0, 0), (0, 0, 0)), ((0, 0, 0), (math.pi, -math.pi / 2, 0))]),
    "lrmate200id7l": ([((0, 0, .330), (0, 0, 1), -170, 170, 370), ((.050, 0, 0), (0, 1, 0), -100, 145, 310),
                       ((0, 0, .440), (0, -1, 0), -70, 213, 410), ((0, 0, .035), (-1, 0, 0), -190, 190, 550),
                       ((.420, 0, 0), (0, -1, 0), -125, 125, 545), ((.080, 0, 0), (-1, 0, 0), -360, 360, 1000)],
                      [((0, 0, 0), (math.pi, -math.pi / 2, 0))]),
    "tx2_60": ([((0, 0, .375), (0, 0, 1), -180, 180, 435), ((0, 0, 0), (0, 1, 0), -127.5, 127.5, 385),
                ((0, .02, .29), (0, 1, 0), -152.5, 152.5, 500), ((0, 0, 0), (0, 0, 1), -270, 270, 995),
                ((0, 0, .31), (0, 1, 0), -121, 132.5, 1065), ((0, 0, .07), (0, 0, 1), -270, 270, 1445)],
               [((0, 0, 0), (0, -math.pi / 2, 0)), ((0, 0, 0), (0, math.pi / 2, 0))]),
}


def published_urdf(key: str) -> str:
    joints, fixed = PUBLISHED[key]
    links = ["base_link"] + [f"link_{i}" for i in range(1, 7)] + [f"fixed_{i}" for i in range(len(fixed) - 1)] + ["tool0"]
    text = [f'<robot name="{key}">'] + [f'<link name="{name}"/>' for name in links]
    for i, (xyz, axis, lo, hi, v) in enumerate(joints, start=1):
        text.append(f'<joint name="joint_{i}" type="revolute"><parent link="{links[i - 1]}"/>'
                    f'<child link="{links[i]}"/><origin xyz="{" ".join(map(str, xyz))}" rpy="0 0 0"/>'
                    f'<axis xyz="{" ".join(map(str, axis))}"/>'
                    f'<limit lower="{R(lo)!r}" upper="{R(hi)!r}" effort="0" velocity="{R(v)!r}"/></joint>')
    for k, (xyz, rpy) in enumerate(fixed):
        text.append(f'<joint name="fixed_joint_{k}" type="fixed"><parent link="{links[6 + k]}"/>'
                    f'<child link="{links[7 + k]}"/><origin xyz="{" ".join(map(str, xyz))}" '
                    f'rpy="{" ".join(repr(float(a)) for a in rpy)}"/></joint>')
    return "\n".join(text + ["</robot>"])


@pytest.mark.parametrize("key", sorted(PUBLISHED))
def test_our_fk_is_pinocchios_on_the_published_urdf(key):
    robot = load_robot(key)
    model = pin.buildModelFromXML(published_urdf(key))
    data = model.createData()
    tool0 = model.getFrameId("tool0")
    q = np.random.default_rng(8).uniform(robot.limits.lower, robot.limits.upper, (300, 6))
    for qi, T in zip(q, robot.fk(q)):
        pin.framesForwardKinematics(model, data, qi)
        np.testing.assert_allclose(data.oMf[tool0].homogeneous, T, atol=1e-9)


@pytest.mark.parametrize("key", sorted(PUBLISHED))
def test_importing_the_published_urdf_finds_its_opw_closed_form(key, tmp_path):
    path = tmp_path / f"{key}.urdf"
    path.write_text(published_urdf(key))
    text, imported = import_urdf(path)
    ours = load_robot(key)
    assert imported.ik_family == "opw"
    for name in ("a1", "a2", "b", "c1", "c2", "c3", "c4"):
        assert getattr(imported.closed_form.params, name) == pytest.approx(getattr(ours.closed_form.params, name), abs=1e-12)
    np.testing.assert_allclose(imported.limits.lower, ours.limits.lower, atol=1e-12)
    np.testing.assert_allclose(imported.limits.velocity, ours.limits.velocity, atol=1e-12)
    q = np.random.default_rng(3).uniform(ours.limits.lower, ours.limits.upper, (100, 6))
    np.testing.assert_allclose(imported.fk(q), ours.fk(q), atol=1e-12)
    assert "inertial data of joint_1: estimated: the URDF has none" in text
    assert "   # assumed" in text and "# robot_file_data" not in text   # a URDF from outside
