"""The rigid-body plant: gravity held by the drives, brakes, a brake fault, a wrench, determinism."""

import numpy as np
import pinocchio as pin
import pytest

from controller.bus import CanopenMaster
from controller.drives import emulate_drives
from controller.drives.axis import AxisParameters
from controller.drives.plant import BRAKE_RELEASE_TIME, RigidBodyBank
from controller.robot.dynamics import ArmDynamics, Payload, energy, inverse_dynamics
from controller.robot.urdf import robot_to_urdf

PERIOD = 0.004
PAYLOAD = Payload.of(4.0, (0.0, 0.02, 0.08))
ON, OFF = np.ones(6, dtype=bool), np.zeros(6, dtype=bool)


def bank(robot, payload=PAYLOAD, friction=True, q0=None, hard_stops=True):
    params = [AxisParameters.of_joint(j) for j in robot.joints]
    if hard_stops:
        b = RigidBodyBank.of_robot(robot, params, PERIOD, payload, friction=friction)
    else:        # free motion: no end stops (the integrator's own properties)
        b = RigidBodyBank(params, PERIOD, ArmDynamics.of_robot(robot, payload), friction=friction)
    b.reset(robot.home if q0 is None else q0)
    return b


def independent_gravity(robot, payload: Payload):
    """Pinocchio's own URDF model with the payload appended at its flange frame: g(q)."""
    model = pin.buildModelFromXML(robot_to_urdf(robot))
    flange = model.frames[model.getFrameId("flange")]
    model.appendBodyToJoint(flange.parentJoint, pin.Inertia(payload.mass, payload.cog, payload.inertia),
                            flange.placement)
    data = model.createData()
    return lambda q: pin.computeGeneralizedGravity(model, data, q)


def random_poses(robot, n, seed=3):
    rng = np.random.default_rng(seed)
    margin = np.radians(10)
    return rng.uniform(robot.limits.lower + margin, robot.limits.upper - margin, size=(n, 6))


def test_at_rest_with_servo_on_each_drive_holds_the_models_gravity_torque(robot):
    gravity = independent_gravity(robot, PAYLOAD)
    for q in random_poses(robot, 20):
        b = bank(robot, q0=q)
        for _ in range(round(0.5 / PERIOD)):     # brakes release after 0.1 s, then it settles
            b.step(q, ON)
        g = gravity(b.q)
        np.testing.assert_allclose(b.torque * b.N, g, rtol=0.01, atol=1e-6)
        assert np.abs(b.q - q).max() < np.radians(0.01)
        assert not b.brake_closed.any()


def test_with_servo_off_the_brakes_hold_the_arm_for_10_s(robot):
    q = random_poses(robot, 1)[0]
    b = bank(robot, q0=q)
    for _ in range(round(10.0 / PERIOD)):
        b.step(q + 0.3, OFF)                     # a target is ignored too
    np.testing.assert_array_equal(b.q, q)
    assert b.brake_closed.all() and not b.brake_slipping.any()


def test_on_enable_the_brake_opens_after_its_release_time_without_a_sag(robot):
    q = np.radians([0, -60, 40, 0, 30, 0])      # the upper arm forward: a big gravity torque on J2
    b = bank(robot, q0=q)
    periods = round(BRAKE_RELEASE_TIME / PERIOD)
    for _ in range(periods - 1):
        b.step(q, ON)
        assert b.brake_closed.all()
    worst = 0.0
    for _ in range(100):
        b.step(q, ON)
        worst = max(worst, np.abs(b.q - q).max())
    assert not b.brake_closed.any()
    assert worst < np.radians(0.005)             # the loop was preloaded with the gravity torque
    b.step(q, OFF)                               # disable: the brake closes at once
    assert b.brake_closed.all()


def test_a_failed_brake_lets_the_arm_fall_and_without_friction_energy_is_conserved(robot):
    q = np.radians([20, -40, 60, 30, -50, 10])
    b = bank(robot, friction=False, q0=q, hard_stops=False)
    b.brake_failed[:] = True
    e0 = sum(energy(b.dynamics, b.q, b.w))
    for _ in range(round(0.5 / PERIOD)):
        b.step(b.q, OFF)
    kinetic, potential = energy(b.dynamics, b.q, b.w)
    assert kinetic > 10.0                         # it fell: 10s of joules
    assert abs(kinetic + potential - e0) < 0.01 * kinetic
    assert b.brake_slipping.any()


def test_a_brake_fault_fall_ends_at_the_hard_stop_beyond_the_software_limit(robot):
    """J2's brake fails with the servo off: the arm falls (J2 from -50 deg towards its -130 deg
    limit) and comes to rest on the mechanical stop 3 deg beyond it, not further."""
    from controller.drives.plant import HARD_STOP_MARGIN

    q = np.radians([0, -50, 0, 0, 30, 0])
    b = bank(robot, payload=Payload.of(4.0, (0, 0, 0.06)), q0=q)
    for _ in range(50):
        b.step(q, ON)
    b.brake_failed[1] = True
    lowest = 0.0
    for _ in range(round(2.0 / PERIOD)):
        b.step(q, OFF)
        lowest = min(lowest, b.q[1])
    stop = robot.joints[1].lower - HARD_STOP_MARGIN
    assert b.q[1] < robot.joints[1].lower                      # past the software limit
    assert abs(b.q[1] - stop) < np.radians(0.5)                # resting on the stop
    assert lowest > stop - np.radians(2.0)                      # the buffer gave a little
    assert abs(b.w[1]) < 1e-3 and b.at_hard_stop[1]
    np.testing.assert_allclose(np.delete(b.q, 1), np.delete(q, 1), atol=1e-9)   # the rest held


def test_a_wrench_at_the_tool_is_carried_by_the_drives_and_saturates_at_the_peak(robot):
    q = np.radians([10, -30, 50, 20, 40, 0])      # (inside the limits: the hard stops)
    point = np.array([0.0, 0.0, 0.1])
    wrench = np.array([0.0, 30.0, -50.0, 0.0, 0.0, 0.0])
    b = bank(robot, q0=q)
    b.wrench, b.wrench_point = wrench, point
    for _ in range(150):
        b.step(q, ON)
    expected = inverse_dynamics(b.dynamics, b.q, np.zeros(6), np.zeros(6), wrench, point)
    np.testing.assert_allclose(b.torque * b.N, expected, rtol=0.01, atol=1e-6)
    b.wrench = np.array([0.0, 0.0, -5000.0, 0.0, 0.0, 0.0])   # far more than the arm can take
    for _ in range(20):
        b.step(q, ON)
    assert b.saturated.any()
    assert np.all(np.abs(b.torque) <= b.peak + 1e-12)


def test_the_plant_is_deterministic(robot):
    def run():
        b = bank(robot)
        t = np.arange(1, 301) * PERIOD
        for k, tk in enumerate(t):
            b.step(robot.home + np.radians(20) * np.sin(2 * np.pi * tk), ON)
        return b.q.copy(), b.w.copy(), b.torque.copy()

    for a, c in zip(run(), run()):
        np.testing.assert_array_equal(a, c)


def test_drives_on_the_bus_report_the_gravity_torque_and_a_failed_brake(robot, channel):
    q = np.radians([0, -50, 70, 20, 40, 0])
    gravity = independent_gravity(robot, PAYLOAD)
    with emulate_drives(robot, channel=channel, plant="dynamics", payload=PAYLOAD, start_position=q) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel) as master:
            fb = master.start()
            for _ in range(round(0.5 / PERIOD)):
                fb = master.cycle(q)
            rated = np.array([j.drive.rated_torque for j in robot.joints])
            ratio = np.array([j.gear_ratio for j in robot.joints])
            g = gravity(drives.positions)
            # 0x6077 is per mille of the rated torque: one count is the resolution
            np.testing.assert_allclose(fb.torque * ratio, g, rtol=0.01, atol=(rated * ratio * 1e-3).max())
            assert not any(drives.brakes_closed)
            fb = master.disable()
            assert all(drives.brakes_closed)
            held = drives.positions
            for _ in range(250):                 # 1 s with the servo off: nothing moves
                fb = master.cycle(None)
            np.testing.assert_array_equal(drives.positions, held)
            drives.faults.inject(2, "brake")     # J2's brake fails: the arm sags, the drive says so
            for _ in range(100):
                fb = master.cycle(None)
            assert drives.positions[1] < held[1] - np.radians(0.5)
            assert fb.state[1].startswith("FAULT")
            assert master.statistics() is not None
            with master.sdo(2) as sdo:
                assert sdo[0x603F].raw == 0xFF10


def test_the_inertia_only_plant_stays_the_default(robot, channel):
    with emulate_drives(robot, channel=channel) as drives:
        assert drives.plant == "inertia"
        with pytest.raises(ValueError, match="needs the dynamics plant"):
            drives.set_payload(PAYLOAD)
    with pytest.raises(ValueError, match="plant must be one of inertia, dynamics"):
        emulate_drives(robot, channel=channel + "-x", plant="rigid")


SWING_START = np.radians([0, -30, 40, 0, 40, 0])


def _swing_targets():
    t = np.arange(1, 376) * PERIOD
    return SWING_START + np.radians([40, 30, 35, 60, 50, 90]) * (1 - np.cos(2 * np.pi * t[:, None] / 1.5)) / 2


def _ideal_swing(robot):
    """The swing's following errors (N, 6) [rad] on lone nominal inertias under the drives' own
    tuning on the arm (:meth:`AxisParameters.on_arm`): what the loops do with no arm behind them."""
    from controller.drives.axis import AxisBank

    b = AxisBank([AxisParameters.of_joint(j).on_arm() for j in robot.joints], PERIOD)
    b.reset(SWING_START)
    errors = []
    for q in np.vstack([np.repeat(SWING_START[None], 50, axis=0), _swing_targets()]):
        b.step(q, ON)
        errors.append(q - b.q)
    return np.array(errors[50:])


def _swing(robot, channel, plant, feed_forward):
    """A fast 1.5 s swing of every axis with the payload; (following errors (N, 6) rad, last feedback)."""
    from controller.robot.feedforward import SetpointTorque

    q0 = SWING_START
    targets = _swing_targets()
    options = {"payload": PAYLOAD} if plant == "dynamics" else {}
    with emulate_drives(robot, channel=channel, plant=plant, start_position=q0, **options) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel) as master:
            master.start()
            model = SetpointTorque(robot, PERIOD, PAYLOAD)
            model.reset(q0)
            errors = []
            for q in np.vstack([np.repeat(q0[None], 50, axis=0), targets]):
                fb = master.cycle(q, model.torque(q) if feed_forward else None)
                errors.append(fb.following_error)
            return np.array(errors[50:]), fb


def test_torque_feed_forward_over_0x60b2_takes_the_arms_dynamics_out_of_the_following_error(robot, channel):
    """The drives' loops are tuned for a lone nominal inertia: the following error of that
    ideal axis (under the same tuning) is the reference; gravity, coupling and payload add to it
    unless the controller sends their torque as feed-forward."""
    ideal = _ideal_swing(robot)
    without, _ = _swing(robot, channel + "-n", "dynamics", False)
    with_ff, fb = _swing(robot, channel + "-f", "dynamics", True)
    extra_without = np.abs(without - ideal).max(axis=0)
    extra_with = np.abs(with_ff - ideal).max(axis=0)
    assert np.all(extra_with < extra_without), (np.degrees(extra_with), np.degrees(extra_without))
    assert extra_with.sum() < 0.4 * extra_without.sum()
    rated = np.array([j.drive.rated_torque for j in robot.joints])
    assert fb.current is not None
    np.testing.assert_allclose(fb.current, fb.torque / rated)   # a linear motor model: 0x6078 = 0x6077


def test_the_bus_frames_carry_the_torque_offset_and_the_current(robot):
    from controller.bus.config import RPDO_BYTES, TPDO_BYTES
    from controller.bus.frames import describe_frame

    assert RPDO_BYTES == (8,) and TPDO_BYTES == (6, 8)
    rpdo = describe_frame(0x202, bytes.fromhex("0F00000001002C01"))
    assert rpdo.endswith("target 65536 torque offset 30 % rated"), rpdo
    tpdo = describe_frame(0x283, bytes.fromhex("00000000F401F401"))
    assert tpdo.endswith("torque 50 % rated current 50 % rated"), tpdo


def test_with_the_model_torque_fed_forward_a_constant_acceleration_is_followed_without_a_lead(robot):
    """J1 (no gravity) accelerates at 2 rad/s^2 with the arm's torque as the offset: the drive's
    P and I parts see the same velocity error, so nothing is left for the integrator to carry
    and the axis neither lags nor runs ahead (a loop that saw the velocity a sub-step early ran
    ahead by a dt / (2 Kp), 0.0014 deg here)."""
    from controller.robot.dynamics import NO_PAYLOAD
    from controller.robot.feedforward import SetpointTorque

    b = bank(robot, payload=NO_PAYLOAD, friction=False)
    model = SetpointTorque(robot, PERIOD, NO_PAYLOAD, friction=False)
    q0 = b.q.copy()
    model.reset(q0)
    for _ in range(40):                              # the brakes open
        b.offset = model.torque(q0)
        b.step(q0, ON)
    for k in range(1, 101):
        q = q0.copy()
        q[0] += 0.5 * 2.0 * (k * PERIOD) ** 2
        b.offset = model.torque(q)
        b.step(q, ON)
    assert b.w[0] > 0.75                             # it really accelerated
    assert abs(q[0] - b.q[0]) < np.radians(0.0003)
    assert abs(b.z[0] * b.J[0] * b.ki[0]) < 0.05 * abs(b.offset[0])   # the feed-forward carries it
