"""Drive units and bus load: increments <-> rad, frame bit lengths, load per configuration."""

import math
import warnings

import numpy as np
import pytest

from controller.bus import BusLoadWarning, CanopenMaster
from controller.fieldbus.busload import frame_bits, predict_load, shortest_period
from controller.fieldbus.scaling import AxisScaling, interpolation_period_code, interpolation_period_of


def test_position_round_trip_within_one_increment(robot):
    rng = np.random.default_rng(6)
    for joint in robot.joints:
        s = AxisScaling.of_joint(joint)
        for q in rng.uniform(joint.lower, joint.upper, 50):
            inc = s.position_to_increments(q)
            assert abs(s.increments_to_position(inc) - q) <= 0.5 / s.increments_per_rad + 1e-15
    j1 = AxisScaling.of_joint(robot.joints[0])
    assert j1.position_to_increments(2 * math.pi) == 131072 * 121


def test_torque_per_mille_of_rated(robot):
    s = AxisScaling.of_joint(robot.joints[1])
    assert s.torque_to_permille(robot.joints[1].drive.rated_torque) == 1000
    assert s.permille_to_torque(500) == pytest.approx(robot.joints[1].drive.rated_torque / 2)
    assert s.torque_to_permille(1e9) == 32767


def test_interpolation_period_codes():
    assert interpolation_period_code(0.004) == (4, -3)
    assert interpolation_period_of(*interpolation_period_code(0.016)) == pytest.approx(0.016)
    with pytest.raises(ValueError, match="whole number of ms"):
        interpolation_period_code(0.00123)


def test_frame_bits_nominal_and_stuffing_bound():
    assert frame_bits(0) == (47, 47 + 33 // 4)
    assert frame_bits(8) == (111, 111 + 97 // 4)
    with pytest.raises(ValueError):
        frame_bits(9)


def test_six_axes_fit_at_4_ms_but_not_at_1_ms():
    at4 = predict_load(6, 0.004, tpdo_bytes=(6, 6))
    at1 = predict_load(6, 0.001, tpdo_bytes=(6, 6))
    assert at4.fits and 0.4 < at4.nominal < at4.worst < 0.6
    assert not at1.fits and at1.nominal > 1.0
    assert 0.002 <= shortest_period(6) <= 0.003


def test_master_warns_when_its_period_overloads_the_bus(robot, channel):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with CanopenMaster(robot, channel=channel, period=0.001) as master:
            assert master.statistics().warnings
    texts = [str(w.message) for w in caught if issubclass(w.category, BusLoadWarning)]
    assert texts and "1 ms" in texts[0] and "at least" in texts[0]
