"""Six emulated drives and the master on a virtual bus, in lockstep: the whole exchange."""

from __future__ import annotations

import gc
import logging

import can
import canopen
import numpy as np
import pytest

from controller.bus import CanopenMaster
from controller.drives import emulate_drives
from controller.drives.axis import AxisBank, AxisParameters
from controller.fieldbus import EDS_PATH
from controller.errors import BusConfigError, BusTimeoutError


def smooth_trajectory(q0: np.ndarray, n: int, period: float) -> np.ndarray:
    """(n, 6) joint targets [rad]: each joint swings 20 deg and back (cosine, 1.2 s)."""
    t = np.arange(1, n + 1)[:, None] * period
    amplitude = np.radians([20, -15, 20, 30, 25, 40])
    return q0 + amplitude * 0.5 * (1 - np.cos(2 * np.pi * t / 1.2))


def test_boot_configure_and_enable_six_drives(cell):
    drives, master = cell
    fb = master.feedback
    assert fb.state == ("OPERATION ENABLED",) * 6
    assert all(sw & 0x6F == 0x27 for sw in fb.statusword)
    assert drives.states == ("OPERATION ENABLED",) * 6
    np.testing.assert_allclose(fb.position, master.robot.description.home, atol=1e-6)
    with master.sdo(3) as sdo:
        assert sdo[0x6060].raw == 8
        assert (sdo[0x60C2][1].raw, sdo[0x60C2][2].raw) == (4, -3)
        assert sdo[0x1017].raw == 50
        assert sdo[0x6061].raw == 8
        assert sdo[0x1A00][1].raw == 0x60410010
    assert all(node.nmt_state == 5 for node in drives.nodes)


def test_streamed_trajectory_is_followed_as_the_axis_model_predicts(cell, robot):
    drives, master = cell
    q0 = master.feedback.position.copy()
    targets = smooth_trajectory(q0, 300, master.period)
    feedback = [master.cycle(q) for q in targets]
    positions = np.array([fb.position for fb in feedback])
    assert all(fb.fresh.all() and fb.enabled for fb in feedback)

    # the same targets, quantised as on the bus, through the axis model offline
    ipr = np.array([s.increments_per_rad for s in master.scalings])
    model = AxisBank([AxisParameters.of_joint(j) for j in robot.joints], master.period)
    model.reset(q0)
    expected = []
    for q in targets:
        model.step(np.rint(q * ipr) / ipr, np.ones(6, bool))
        expected.append(np.rint(model.q * ipr) / ipr)
    np.testing.assert_allclose(positions, np.array(expected), atol=1.01 / ipr.min())

    errors = np.array([fb.following_error for fb in feedback])
    assert np.abs(errors).max() > 1e-4                 # it lags ...
    assert np.abs(errors).max() < np.radians(2)        # ... within the window
    torques = np.array([fb.torque for fb in feedback])
    assert np.abs(torques).max() > 0


def test_constant_speed_gives_the_steady_following_error(cell, robot):
    drives, master = cell
    q0 = master.feedback.position.copy()
    v = np.radians([30, 30, 30, 60, 60, 90])
    for k in range(1, 200):
        fb = master.cycle(q0 + v * k * master.period)
    predicted = [AxisParameters.of_joint(j).steady_following_error(vi) for j, vi in zip(robot.joints, v)]
    np.testing.assert_allclose(fb.following_error, predicted, rtol=0.01)
    np.testing.assert_allclose(fb.velocity, v, rtol=0.01)


@pytest.mark.parametrize("suffix", [".log", ".asc", ".blf"])
def test_bus_log_decodes_back_to_cob_ids_and_values(robot, channel, tmp_path, suffix):
    path = tmp_path / f"cell{suffix}"
    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel, log=path) as master:
            master.start()
            q0 = master.feedback.position.copy()
            for k in range(1, 11):
                fb = master.cycle(q0 + 0.001 * k)
            sent = np.rint((q0 + 0.01) * master._ipr).astype(int)
    frames = list(can.LogReader(path))
    ids = [m.arbitration_id for m in frames]
    assert frames[0].arbitration_id == 0x000 and bytes(frames[0].data) == b"\x81\x00"
    assert {0x701, 0x702, 0x703, 0x704, 0x705, 0x706} <= set(ids)
    assert any(0x601 <= i <= 0x606 for i in ids) and any(0x581 <= i <= 0x586 for i in ids)
    assert ids.count(0x080) >= 10
    rpdo = [m for m in frames if m.arbitration_id == 0x203][-1]
    assert int.from_bytes(rpdo.data[:2], "little") == 0x000F
    assert int.from_bytes(rpdo.data[2:6], "little", signed=True) == sent[2]
    tpdo = [m for m in frames if m.arbitration_id == 0x183][-1]
    assert int.from_bytes(tpdo.data[:2], "little") & 0x6F == 0x27
    position = int.from_bytes(tpdo.data[2:6], "little", signed=True)
    assert position == round(fb.position[2] * master._ipr[2])
    times = [m.timestamp for m in frames]
    assert times == sorted(times)                     # bus time, stamped in order


def test_disable_and_shut_down_cleanly(robot, channel, caplog, bus_threads):
    caplog.set_level(logging.WARNING)
    with emulate_drives(robot, channel=channel) as drives:
        master = CanopenMaster(robot, simulation=drives.simulation, channel=channel)
        master.start()
        fb = master.disable()
        assert fb.state == ("SWITCH ON DISABLED",) * 6
        master.shutdown()
        master.shutdown()   # idempotent
        with pytest.raises(BusConfigError, match="shut down"):
            master.cycle(np.zeros(6))
    drives.shutdown()
    gc.collect()
    assert bus_threads() == []
    assert not [r for r in caplog.records if "not properly shut down" in r.getMessage()]


def test_boot_without_drives_names_the_missing_axes(robot, channel):
    with CanopenMaster(robot, channel=channel) as master:
        with pytest.raises(BusTimeoutError, match=r"no boot-up from axis 1, 2, 3, 4, 5, 6") as err:
            master.boot(timeout=0.05)
        assert err.value.axis == 1


def test_cycle_before_configure_and_bad_targets_are_refused(robot, channel):
    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel) as master:
            with pytest.raises(BusConfigError, match="start"):
                master.cycle(np.zeros(6))
            master.start()
            with pytest.raises(ValueError, match=r"shape \(5,\)"):
                master.cycle(np.zeros(5))
            with pytest.raises(BusConfigError, match="clock"):
                CanopenMaster(robot, channel=channel + "x", clock="sundial")


def test_every_eds_object_answers_over_sdo(cell):
    drives, master = cell
    od = canopen.import_od(str(EDS_PATH), 2)
    count = 0
    with master.sdo(2) as sdo:
        for obj in od.values():
            members = [obj] if isinstance(obj, canopen.objectdictionary.ODVariable) else list(obj.values())
            for var in members:
                if var.readable:
                    sdo.upload(var.index, var.subindex)
                    count += 1
    assert count > 60


def test_a_third_party_master_walks_the_state_machine_over_sdo(robot, channel):
    """A plain canopen network (not ours) drives node 4 with SDO controlword writes."""
    with emulate_drives(robot, channel=channel):
        network = canopen.Network()
        network.NOTIFIER_CYCLE = 0.05   # stop within 50 ms
        network.connect(interface="virtual", channel=channel)
        try:
            node = network.add_node(4, str(EDS_PATH))
            assert node.sdo[0x6041].raw & 0x4F == 0x40           # SWITCH ON DISABLED
            node.sdo[0x6040].raw = 0x06
            assert node.sdo[0x6041].raw & 0x6F == 0x21           # READY TO SWITCH ON
            node.sdo[0x6040].raw = 0x07
            node.sdo[0x6040].raw = 0x0F
            assert node.sdo[0x6041].raw & 0x6F == 0x27           # OPERATION ENABLED
            with pytest.raises(canopen.SdoAbortedError):
                node.sdo[0x6060].raw = 2                         # velocity mode is not supported
            node.sdo[0x6060].raw = 3                             # profile velocity is, while enabled
            assert node.sdo[0x6061].raw == 3
            with pytest.raises(canopen.SdoAbortedError):
                node.sdo[0x6041].raw = 0                         # read-only
        finally:
            network.disconnect()


def test_holding_after_enable_keeps_every_axis_where_it_stands(cell):
    drives, master = cell
    q0 = master.feedback.position.copy()
    for _ in range(50):
        fb = master.cycle(None)
    assert fb.enabled
    np.testing.assert_allclose(fb.position, q0, atol=1e-6)


def test_canopen_basenode402_walks_our_drive(robot, channel):
    """canopen's own CiA 402 master (BaseNode402, over SDO) enables and disables node 2."""
    with emulate_drives(robot, channel=channel):
        network = canopen.Network()
        network.NOTIFIER_CYCLE = 0.05
        network.connect(interface="virtual", channel=channel)
        try:
            node = canopen.BaseNode402(2, str(EDS_PATH))
            network.add_node(node)
            node.setup_402_state_machine(read_pdos=False)
            node.op_mode = "CYCLIC SYNCHRONOUS POSITION"
            assert node.op_mode == "CYCLIC SYNCHRONOUS POSITION"
            node.state = "OPERATION ENABLED"
            assert node.state == "OPERATION ENABLED"
            node.state = "SWITCH ON DISABLED"
            assert node.state == "SWITCH ON DISABLED"
        finally:
            network.disconnect()


def test_a_target_step_saturates_the_torque_and_sets_internal_limit(cell, robot):
    drives, master = cell
    q = master.feedback.position.copy()
    q[5] += 0.02                                   # J6 jumps 1.1 deg in one period
    fb = master.cycle(q)
    peak = robot.joints[5].drive.peak_torque
    assert 0.5 * peak < fb.torque[5] <= peak * 1.001   # the period's mean, clipped at the peak
    assert fb.statusword[5] & (1 << 11)            # internal limit active
    for _ in range(100):
        fb = master.cycle(q)
    assert fb.enabled and abs(fb.following_error[5]) < 1e-4
    assert not fb.statusword[5] & (1 << 11)
