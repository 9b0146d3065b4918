"""Rigid-body dynamics with a payload: against Pinocchio directly, and physical sanity checks."""

import numpy as np
import pinocchio as pin
import pytest

from controller.robot.dynamics import (ArmDynamics, Payload, energy, forward_dynamics, friction_torque,
                                       gravity_torque, inverse_dynamics, mass_matrix)
from controller.robot.urdf import robot_to_urdf

G = 9.81
PAYLOAD = Payload.of(4.0, (0.01, -0.02, 0.06), (0.004, 0.005, 0.003))


@pytest.fixture(scope="module")
def dyn(sr4c):
    return ArmDynamics.of_robot(sr4c, PAYLOAD)


@pytest.fixture(scope="module")
def states(random_joints):
    rng = np.random.default_rng(7)
    q = random_joints[:30]
    return q, rng.normal(0, 1.0, q.shape), rng.normal(0, 5.0, q.shape)


def test_gravity_equals_pinocchio_on_the_urdf_model_with_the_payload_added(sr4c, dyn, random_joints):
    """An independent model: Pinocchio's own URDF parser, the payload appended at its flange frame."""
    model = pin.buildModelFromXML(robot_to_urdf(sr4c))
    flange = model.frames[model.getFrameId("flange")]
    model.appendBodyToJoint(flange.parentJoint, pin.Inertia(4.0, np.array([0.01, -0.02, 0.06]),
                                                            np.diag([0.004, 0.005, 0.003])), flange.placement)
    data = model.createData()
    for q in random_joints[:20]:
        np.testing.assert_allclose(gravity_torque(dyn, q), pin.computeGeneralizedGravity(model, data, q), atol=1e-9)
    batch = gravity_torque(dyn, random_joints[:5])
    assert batch.shape == (5, 6)


def test_aba_inverts_rnea_and_rnea_is_m_qdd_plus_h(dyn, states):
    q, qd, qdd = states
    tau = inverse_dynamics(dyn, q, qd, qdd)
    np.testing.assert_allclose(forward_dynamics(dyn, q, qd, tau), qdd, atol=1e-8)
    for k in range(5):
        h = inverse_dynamics(dyn, q[k], qd[k], np.zeros(6))
        np.testing.assert_allclose(tau[k], mass_matrix(dyn, q[k]) @ qdd[k] + h, atol=1e-9)


def test_a_long_batch_gives_what_one_rnea_per_sample_gives(dyn, random_joints):
    """From BATCH_FROM samples on the batch goes to Pinocchio's rneaInParallel in one call."""
    from controller.robot.dynamics import BATCH_FROM

    rng = np.random.default_rng(3)
    q = np.resize(random_joints, (BATCH_FROM + 7, 6))
    qd, qdd = rng.normal(0, 1.0, q.shape), rng.normal(0, 5.0, q.shape)
    one_by_one = np.array([pin.rnea(dyn.model, dyn.data, *row) for row in zip(q, qd, qdd)])
    np.testing.assert_allclose(inverse_dynamics(dyn, q, qd, qdd), one_by_one, atol=1e-9)
    gravity = np.array([pin.computeGeneralizedGravity(dyn.model, dyn.data, row) for row in q])
    np.testing.assert_allclose(gravity_torque(dyn, q), gravity, atol=1e-9)
    with pytest.raises(ValueError, match="same shape"):
        inverse_dynamics(dyn, q, qd[:-1], qdd)


def test_mass_matrix_is_symmetric_positive_definite_with_the_rotors_on_its_diagonal(sr4c, dyn, random_joints):
    bare = ArmDynamics.of_robot(sr4c, PAYLOAD, armature=False)
    rotors = np.array([j.drive.rotor_inertia * j.gear_ratio ** 2 for j in sr4c.joints])
    for q in random_joints[:10]:
        M = mass_matrix(dyn, q)
        assert np.allclose(M, M.T) and np.linalg.eigvalsh(M).min() > 0
        np.testing.assert_allclose(M - mass_matrix(bare, q), np.diag(rotors), atol=1e-12)


def test_gravity_is_the_gradient_of_the_potential_energy(dyn, random_joints):
    h = 1e-6
    for q in random_joints[:10]:
        grad = [(energy(dyn, q + h * e, np.zeros(6))[1] - energy(dyn, q - h * e, np.zeros(6))[1]) / (2 * h)
                for e in np.eye(6)]
        np.testing.assert_allclose(gravity_torque(dyn, q), grad, atol=1e-5)


def test_joint1_about_the_vertical_carries_no_gravity_and_the_payload_adds_its_weight(sr4c, dyn, random_joints):
    empty = ArmDynamics.of_robot(sr4c)
    point_mass = empty.with_payload(Payload.of(4.0, (0.0, 0.0, 0.0)))
    for q in random_joints[:10]:
        assert abs(gravity_torque(dyn, q)[0]) < 1e-9
        extra = gravity_torque(point_mass, q) - gravity_torque(empty, q)
        # virtual work: 4 kg at the flange weighs J^T (0, 0, -m g) less on the drives' side
        np.testing.assert_allclose(extra, -sr4c.jacobian(q)[:3].T @ [0, 0, -4.0 * G], atol=1e-9)


def test_a_wrench_at_the_tool_is_taken_by_the_joints_through_the_jacobian(sr4c, dyn, random_joints):
    wrench = np.array([30.0, -10.0, -50.0, 1.0, 2.0, -3.0])
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.0, 0.12]
    for q in random_joints[:10]:
        zero = np.zeros(6)
        tau = inverse_dynamics(dyn, q, zero, zero, wrench, point=(0.0, 0.0, 0.12))
        np.testing.assert_allclose(tau - gravity_torque(dyn, q), -sr4c.jacobian(q, tool).T @ wrench, atol=1e-9)
        qdd = forward_dynamics(dyn, q, zero, tau, wrench, point=(0.0, 0.0, 0.12))
        np.testing.assert_allclose(qdd, zero, atol=1e-8)


def test_power_balance_the_torques_do_the_work_the_energy_shows(dyn, random_joints):
    """Free motion under gravity alone (tau = 0): d(T + V)/dt = 0 along a short integration."""
    q, qd = random_joints[3].copy(), np.zeros(6)
    e0 = sum(energy(dyn, q, qd))
    dt = 1e-4
    for _ in range(2000):   # 0.2 s, midpoint (RK2)
        a1 = forward_dynamics(dyn, q, qd, np.zeros(6))
        qm, vm = q + 0.5 * dt * qd, qd + 0.5 * dt * a1
        a2 = forward_dynamics(dyn, qm, vm, np.zeros(6))
        q, qd = q + dt * vm, qd + dt * a2
    kinetic, potential = energy(dyn, q, qd)
    assert kinetic > 1.0   # it fell
    assert abs(kinetic + potential - e0) < 1e-3 * kinetic


def test_friction_opposes_motion_is_zero_at_rest_and_grows_with_the_load(dyn):
    qd = np.array([0.5, -0.5, 0.0, 1e-4, -2.0, 3.0])
    f = friction_torque(qd, dyn.viscous, dyn.coulomb)
    assert np.all(f * qd >= 0) and f[2] == 0.0
    np.testing.assert_allclose(f[[0, 1, 4, 5]], (dyn.viscous * qd + dyn.coulomb * np.sign(qd))[[0, 1, 4, 5]],
                               rtol=1e-6)
    loaded = friction_torque(qd, dyn.viscous, dyn.coulomb, dyn.efficiency, np.full(6, 100.0))
    assert np.all(np.abs(loaded[[0, 1, 4, 5]]) > np.abs(f[[0, 1, 4, 5]]))
    np.testing.assert_allclose(loaded[0] - f[0], (1 - dyn.efficiency[0]) * 100.0, rtol=1e-6)


@pytest.mark.parametrize("args, message", [
    ((-1.0,), "payload mass must be 0 to 100 kg"),
    ((float("nan"),), "payload mass"),
    ((4.0, (0, 0, 3.0)), "3 m from the flange"),
    ((4.0, (0, float("inf"), 0)), "3 finite numbers"),
    ((4.0, (0, 0, 0), (0.001, 0.001, 0.01)), "payload inertia is not physical"),
])
def test_a_bad_payload_says_what_is_wrong(args, message):
    with pytest.raises(ValueError, match=message):
        Payload.of(*args)


def test_setpoint_torque_is_the_inverse_dynamics_of_the_commanded_motion(sr4c, dyn):
    from controller.robot.feedforward import SetpointTorque

    T = 0.004
    model = SetpointTorque(sr4c, T, PAYLOAD)
    t = np.arange(0, 40) * T
    qs = sr4c.home + np.outer(np.sin(2 * np.pi * t), [0.3, -0.2, 0.4, 0.5, -0.3, 0.6])
    model.reset(qs[0])
    for k in range(1, 3):
        model.torque(qs[k])
    q2, q1, q = qs[1], qs[2], qs[3]
    tau = model.torque(q)
    v, a = (q - q1) / T, (q - 2 * q1 + q2) / T ** 2
    expected = inverse_dynamics(dyn, 0.5 * (q + q1), v, a)
    expected = expected + friction_torque(v, dyn.viscous, dyn.coulomb, dyn.efficiency, expected)
    np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12)
    model.reset(sr4c.home)                                  # at rest: the gravity torque
    np.testing.assert_allclose(model.torque(sr4c.home), gravity_torque(dyn, sr4c.home), atol=1e-9)


def test_a_load_change_while_streaming_reaches_the_offset_gradually_and_the_model_at_once(sr4c):
    """A LOAD with the drives enabled: supervision's model has the new payload from the next
    setpoint, the torque sent blends over LOAD_BLEND_TIME (no kick); with the drives off, at once."""
    from controller.robot.dynamics import NO_PAYLOAD, ArmDynamics, gravity_torque
    from controller.robot.feedforward import LOAD_BLEND_TIME, SetpointTorque

    T = 0.004
    q = sr4c.home
    bare = gravity_torque(ArmDynamics.of_robot(sr4c, NO_PAYLOAD), q)
    loaded = gravity_torque(ArmDynamics.of_robot(sr4c, PAYLOAD), q)
    model = SetpointTorque(sr4c, T, NO_PAYLOAD, friction=False)
    model.reset(q)
    np.testing.assert_allclose(model.torque(q), bare, atol=1e-9)
    model.set_payload(PAYLOAD)
    steps = round(LOAD_BLEND_TIME / T)
    offsets = []
    for _ in range(steps):
        np.testing.assert_allclose(model.torque(q), loaded, atol=1e-9)   # the model: at once
        offsets.append(model.offset[1])
    assert bare[1] < offsets[0] < offsets[steps // 2] < offsets[-1]      # J2's offset: on its way
    np.testing.assert_allclose(offsets[-1], loaded[1], atol=1e-9)
    assert not model.blending
    model.set_payload(NO_PAYLOAD)                                      # the drives go off: no blend
    model.reset(q)
    model.torque(q)
    np.testing.assert_allclose(model.offset, bare, atol=1e-9)
