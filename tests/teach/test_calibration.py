"""TCP and user frame calibration from simulated touches (the vendor pendants' methods)."""

import numpy as np
import pytest

from controller.motion.rotations import pose_to_matrix, rotation_angle, rpy_to_matrix
from controller.robot import load_robot
from controller.teach import MIN_SPREAD, calibrate_frame, calibrate_tcp

TOOL = pose_to_matrix(np.array([0.012, -0.025, 0.180, 0.0, 0.0, 0.0]))   # a gripper's tip
REFERENCE = np.array([0.45, 0.05, 0.20])                                     # the fixed spike


def touches(flange2tcp, reference, tilts_deg):
    """Flange poses (N, 4, 4) that put the tool tip on ``reference``, tool pointing down and
    tilted by the given RPY angles (deg)."""
    down = rpy_to_matrix(np.array([np.pi, 0.0, 0.0]))
    out = []
    for tilt in tilts_deg:
        world2tcp = np.eye(4)
        world2tcp[:3, :3] = rpy_to_matrix(np.radians(tilt)) @ down
        world2tcp[:3, 3] = reference
        out.append(world2tcp @ np.linalg.inv(flange2tcp))
    return np.array(out)


FOUR = [(0, 0, 0), (35, 0, 0), (0, 35, 90), (-30, -30, 180)]


def test_four_touches_of_a_known_tool_recover_it_within_0_01_mm():
    result = calibrate_tcp(touches(TOOL, REFERENCE, FOUR))
    assert np.linalg.norm(result.flange2tcp[:3, 3] - TOOL[:3, 3]) < 1e-5
    assert np.linalg.norm(result.reference - REFERENCE) < 1e-5
    assert result.max_error_mm < 1e-3 and not result.warn
    assert "mean error" in result.summary() and "x=12.000" in result.summary()


def test_the_error_report_shows_a_bad_touch():
    T = touches(TOOL, REFERENCE, FOUR)
    T[2, :3, 3] += [0.0008, 0.0, 0.0]              # one touch 0.8 mm off the spike
    result = calibrate_tcp(T)
    assert 0.2 < result.max_error_mm < 0.8
    assert 0.05 < result.mean_error_mm < result.max_error_mm
    np.testing.assert_allclose(result.errors * 1e3,
                               np.linalg.norm(np.einsum("nij,j->ni", T[:, :3, :3],
                                                        result.flange2tcp[:3, 3])
                                              + T[:, :3, 3] - result.reference, axis=1) * 1e3)


def test_the_sr4c_touching_through_its_kinematics_recovers_the_tool():
    robot = load_robot("sr4c")
    T = touches(TOOL, REFERENCE, FOUR)
    q = [robot.ik_nearest(t @ TOOL, robot.home, tool=TOOL) for t in T]     # joints at each touch
    flanges = robot.fk(np.array(q), tool=np.eye(4))
    result = calibrate_tcp(flanges)
    assert np.linalg.norm(result.flange2tcp[:3, 3] - TOOL[:3, 3]) < 1e-5


def test_nearly_parallel_orientations_warn():
    alike = [(0, 0, 0), (2, 0, 0), (0, 2, 0), (1, 1, 0)]
    result = calibrate_tcp(touches(TOOL, REFERENCE, alike))
    assert result.warn and result.spread < MIN_SPREAD
    assert "too alike" in result.warning and "warning" in result.summary()
    # the reason to warn: a 0.1 mm touch error now moves the tip by millimetres
    T = touches(TOOL, REFERENCE, alike)
    T[1, :3, 3] += [0.0, 0.0, 0.0001]
    assert np.linalg.norm(calibrate_tcp(T).flange2tcp[:3, 3] - TOOL[:3, 3]) > 0.001


def test_touches_turned_about_one_axis_only_are_refused():
    # the tool turned about its own axis: the tip is free along that axis (the least-squares
    # answer put it at z = 0 on the flange, 180 mm off), so no tip is given at all
    with pytest.raises(ValueError, match="undetermined.*one axis only"):
        calibrate_tcp(touches(TOOL, REFERENCE, [(0, 0, 0), (0, 0, 90), (0, 0, 180), (0, 0, 270)]))


def test_the_tcp_uncertainty_is_the_real_scatter_of_the_tip_not_the_residual():
    # 400 seeded calibrations with 0.1 mm touch noise: the reported 1-sigma uncertainty of the
    # tip matches the real scatter of the solved tips, which the residual errors understate
    rng = np.random.default_rng(7)
    real, reported, residual, touch_error = [], [], [], []
    for _ in range(400):
        T = touches(TOOL, REFERENCE, FOUR)
        noise = rng.normal(0.0, 1e-4, (4, 3))
        T[:, :3, 3] += noise
        touch_error.append(np.linalg.norm(noise, axis=1).mean())
        result = calibrate_tcp(T)
        real.append(result.flange2tcp[:3, 3] - TOOL[:3, 3])
        reported.append(result.tip_sigma)
        residual.append(result.mean_error_mm * 1e-3)
    scatter = np.std(np.array(real), axis=0)
    typical = np.sqrt(np.mean(np.array(reported) ** 2, axis=0))
    np.testing.assert_allclose(typical, scatter, rtol=0.25)
    assert np.mean(residual) < 0.75 * np.mean(touch_error)     # what the old report called the error
    assert "TCP uncertainty" in result.summary()


def test_tcp_and_z_x_gives_the_tool_orientation():
    tool = pose_to_matrix(np.array([0.01, 0.02, 0.15, 0.3, -0.2, 0.5]))
    T = touches(tool, REFERENCE, FOUR)
    last = T[-1]
    world2tcp = last @ tool
    z_axis, x_axis = world2tcp[:3, 2], world2tcp[:3, 0]
    at_z, at_x = last.copy(), last.copy()
    at_z[:3, 3] -= 0.08 * z_axis        # moved back: the spike now on the tool's +Z axis
    at_x[:3, 3] -= 0.06 * x_axis        # and on its +X axis
    result = calibrate_tcp(T, at_z, at_x)
    assert rotation_angle(result.flange2tcp[:3, :3], tool[:3, :3]) < 1e-9
    np.testing.assert_allclose(result.flange2tcp[:3, 3], tool[:3, 3], atol=1e-9)
    assert result.orthogonality < 1e-9


def test_elongator_poses_that_turn_are_refused():
    T = touches(TOOL, REFERENCE, FOUR)
    turned = T[-1] @ pose_to_matrix(np.array([0, 0, -0.05, 0.1, 0, 0]))
    with pytest.raises(ValueError, match="world2flange_z is turned"):
        calibrate_tcp(T, turned, turned)
    with pytest.raises(ValueError, match="both"):
        calibrate_tcp(T, T[-1])


@pytest.mark.parametrize("bad,match", [
    (np.zeros((4, 3, 4)), r"\(N, 4, 4\).*\(4, 3, 4\)"),
    (np.tile(np.eye(4), (3, 1, 1)), "4 to 1000 poses, got 3"),
    (np.tile(np.eye(4) * 2, (4, 1, 1)), "rigid|world2flange"),
])
def test_bad_touches_are_refused_with_the_shape(bad, match):
    with pytest.raises(ValueError, match=match):
        calibrate_tcp(bad)


@pytest.mark.parametrize("seed", range(20))
def test_seeded_round_trip_of_random_tools(seed):
    rng = np.random.default_rng(seed)
    tool = pose_to_matrix(np.concatenate([rng.uniform(-0.1, 0.1, 2), rng.uniform(0.05, 0.3, 1),
                                          rng.uniform(-np.pi, np.pi, 3)]))
    reference = rng.uniform(-0.5, 0.5, 3)
    tilts = [(0, 0, 0)] + [tuple(rng.uniform(-40, 40, 2)) + (rng.uniform(-180, 180),)
                           for _ in range(rng.integers(3, 8))]
    T = touches(tool, reference, tilts)
    result = calibrate_tcp(T)
    assert np.linalg.norm(result.flange2tcp[:3, 3] - tool[:3, 3]) < 1e-8
    assert np.linalg.norm(result.reference - reference) < 1e-8
    assert result.max_error_mm < 1e-5


# --- user frames ---------------------------------------------------------------------------


def frame_points(world2frame, pts_in_frame):
    return [world2frame[:3, :3] @ p + world2frame[:3, 3] for p in np.asarray(pts_in_frame)]


KNOWN = pose_to_matrix(np.array([0.5, -0.2, 0.3, 0.1, -0.2, 0.7]))


def test_three_points_recover_a_known_frame():
    o, px, py = frame_points(KNOWN, [(0, 0, 0), (0.3, 0, 0), (0.1, 0.2, 0)])
    result = calibrate_frame(o, px, py)
    np.testing.assert_allclose(result.world2frame, KNOWN, atol=1e-12)
    assert result.x_distance == pytest.approx(0.3)
    assert result.orthogonality == pytest.approx(np.pi / 2 - np.arctan2(0.2, 0.1))
    assert not result.warn and result.max_plane_error_mm == 0.0


def test_a_frame_result_shows_its_orientation():
    turned = pose_to_matrix(np.array([0.3, -0.1, 0.15, 0.0, 0.0, np.radians(30)]))
    o, px, py = frame_points(turned, [(0, 0, 0), (0.3, 0, 0), (0.1, 0.2, 0)])
    summary = calibrate_frame(o, px, py).summary()
    assert "rx=0.000 ry=0.000 rz=30.000 deg" in summary.replace("-0.000", "0.000")


def test_more_plane_points_fit_the_plane_and_report_their_distances():
    o, px, py, a, b = frame_points(KNOWN, [(0, 0, 0), (0.3, 0, 0), (0, 0.25, 0),
                                           (0.2, 0.2, 0.0005), (0.1, 0.3, -0.0005)])
    result = calibrate_frame(o, px, py, [a, b])
    assert 0.0001 < result.max_plane_error_mm < 0.5
    assert rotation_angle(result.world2frame[:3, :3], KNOWN[:3, :3]) < np.radians(0.3)
    assert np.linalg.norm(result.world2frame[:3, 3] - KNOWN[:3, 3]) < 5e-4


def test_collinear_or_coincident_points_are_refused():
    o, px, py = frame_points(KNOWN, [(0, 0, 0), (0.3, 0, 0), (0.6, 0.01, 0)])
    with pytest.raises(ValueError, match="from the X axis"):
        calibrate_frame(o, px, py)
    with pytest.raises(ValueError, match="on_x is only"):
        calibrate_frame(o, o + 1e-4, py)
    with pytest.raises(ValueError, match=r"in_xy must be a position of shape \(3,\), got shape \(2,\)"):
        calibrate_frame(o, px, [0.1, 0.2])


def test_points_close_together_warn():
    o, px, py = frame_points(KNOWN, [(0, 0, 0), (0.02, 0, 0), (0, 0.03, 0)])
    assert calibrate_frame(o, px, py).warn


@pytest.mark.parametrize("seed", range(20))
def test_seeded_round_trip_of_random_frames(seed):
    rng = np.random.default_rng(100 + seed)
    frame = pose_to_matrix(np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-np.pi, np.pi, 3)]))
    x = rng.uniform(0.1, 0.5)
    y_point = (rng.uniform(-0.3, 0.3), rng.uniform(0.1, 0.5), 0.0)
    o, px, py = frame_points(frame, [(0, 0, 0), (x, 0, 0), y_point])
    np.testing.assert_allclose(calibrate_frame(o, px, py).world2frame, frame, atol=1e-10)
