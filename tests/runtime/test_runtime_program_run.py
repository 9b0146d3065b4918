"""Programs on the cabinet (lockstep, six emulated drives): run, hold/continue, step, stop,
override, T1 cap, E-stop and injected drive faults."""

import math

import numpy as np
import pytest

from controller.runtime.kernel.states import State
from runtime_helpers import tcp_path_distance


def setpoints(cabinet):
    rec = cabinet.kernel.observation.recorder.arrays()
    return rec["time"], rec["target"], rec["position"], rec["velocity"]


def run_program(op, name="moves", mode="AUTO", hold_at=None, hold_for=0.5, override_at=None,
                timeout=30.0):
    c = op.c
    op.ready(mode, enabling=mode != "AUTO")
    op.ok("load_program", program=name)
    c.kernel.observation.recorder.start()
    op.ok("run")
    if override_at is not None:
        op.advance(override_at[0])
        op.ok("set_override", percent=override_at[1])
    if hold_at is not None:
        op.advance(hold_at)
        op.ok("hold")
        assert op.state() == State.HELD
        op.advance(hold_for)
        assert np.abs(c.kernel.feedback.velocity).max() < 1e-3        # it stands, on the path
        op.ok("continue")
    op.wait_state(State.IDLE, timeout)
    c.kernel.observation.recorder.stop()
    return setpoints(c)


def stop_where_the_robot_stands(op):
    """Stop a program held off its path: it ends stopped, and the setpoint stays put."""
    q = op.c.kernel.supervisor.q_cmd.copy()
    op.ok("stop")
    op.wait_state(State.IDLE, 1.0)
    assert op.c.kernel.supervisor.program_state == "stopped"
    op.advance(0.3)
    np.testing.assert_array_equal(op.c.kernel.supervisor.q_cmd, q)
    assert not op.cmd("continue").ok               # aborted, not held


def test_program_runs_to_its_end_with_io(cabinet, op):
    t, target, pos, _ = run_program(op)
    assert cabinet.kernel.supervisor.program_state == "done" and cabinet.kernel.io.outputs[1]
    np.testing.assert_allclose(pos[-1], np.radians([0, 0, 0, 0, 30, 0]), atol=1e-4)
    assert cabinet.kernel.alarms.active() == []
    assert np.all(cabinet.robot.limits.within(pos))
    assert np.degrees(cabinet.kernel.observation.recorder.max_following_error).max() < 1.0
    lines = cabinet.kernel.observation.recorder.arrays()["line"]
    assert {2, 3, 4, 6, 7} <= set(lines.tolist())


def test_hold_and_continue_resume_the_same_path(cabinet, op, programs, tmp_path):
    _, free, _, _ = run_program(op)
    cabinet.kernel.io.set_output(2, False)
    _, held, _, vel = run_program(op, hold_at=1.2, hold_for=0.6)
    # the held run stood still for a while mid-program...
    standing = np.abs(np.diff(held, axis=0)).max(axis=1) == 0.0
    assert standing[int(1.3 / cabinet.period):int(1.8 / cabinet.period)].any()
    assert len(held) > len(free) + 0.5 / cabinet.period
    # ...and every setpoint it sent lies on the path of the unheld run
    assert tcp_path_distance(held, free).max() < 1e-6
    np.testing.assert_allclose(held[-1], free[-1], atol=1e-12)


def test_override_change_during_motion_is_smooth_and_on_the_path(cabinet, op):
    _, free, _, _ = run_program(op)
    t_free = len(free) * cabinet.period
    _, slow, _, _ = run_program(op, override_at=(1.0, 30))
    assert tcp_path_distance(slow, free).max() < 1e-5   # rad: the same path (a few micrometres)
    assert len(slow) * cabinet.period > t_free + 1.0
    v = np.diff(slow, axis=0) / cabinet.period
    a = np.diff(v, axis=0) / cabinet.period
    assert np.all(np.abs(a).max(axis=0) <= cabinet.robot.limits.acceleration)
    assert cabinet.kernel.override == pytest.approx(0.3)


def test_t1_caps_the_tcp_speed_of_a_fast_program(cabinet, op):
    _, target, pos, _ = run_program(op, name="fast", mode="T1")
    p = cabinet.robot.fk(target)[:, :3, 3]
    v = np.linalg.norm(np.diff(p, axis=0), axis=1) / cabinet.period
    assert 0.2 < v.max() <= 0.250 * 1.01
    qd = np.abs(np.diff(target, axis=0)) / cabinet.period
    assert np.all(qd.max(axis=0) <= 0.25 * cabinet.robot.limits.velocity * 1.01)   # joints reduced too
    assert cabinet.kernel.alarms.active() == []
    # the same program in T2 runs at its programmed 1000 mm/s
    cabinet.kernel.io.set_output(1, False)
    op.ok("set_mode", mode="T2")
    op.enable()
    cabinet.kernel.observation.recorder.start()
    op.ok("run")
    op.wait_state(State.IDLE, 20)
    _, target2, _, _ = setpoints(cabinet)
    v2 = np.linalg.norm(np.diff(cabinet.robot.fk(target2)[:, :3, 3], axis=0), axis=1) / cabinet.period
    assert v2.max() > 0.5


def test_step_executes_one_instruction_at_a_time(cabinet, op):
    op.ready("T1")
    op.ok("load_program", program="moves")
    home = np.radians([0, 0, 0, 0, 30, 0])
    lines = []
    expected_tcp = [[385, 0, 654.378], [385, 150, 654.378], [385, -150, 554.378], [385, -150, 554.378]]
    for k in range(4):                 # MOVJ HOME, MOVL A, MOVL B, SET DO[2]
        op.ok("step")
        op.wait_state(State.HELD, 10)
        q = cabinet.kernel.supervisor.q_cmd.copy()
        op.advance(0.1)
        np.testing.assert_array_equal(cabinet.kernel.supervisor.q_cmd, q)          # it stopped at the instruction's end
        np.testing.assert_allclose(cabinet.robot.fk(q)[:3, 3] * 1e3, expected_tcp[k], atol=0.01)
        assert cabinet.kernel.io.outputs[1] == (k == 3)
        lines.append(op.ok("get_state")["line"])
    op.ok("continue")
    op.wait_state(State.IDLE, 10)
    np.testing.assert_allclose(cabinet.kernel.supervisor.q_cmd, home, atol=1e-6)
    assert lines[0] < lines[1] < lines[2]


def test_stop_aborts_with_a_controlled_stop_on_the_path(cabinet, op):
    _, free, _, _ = run_program(op)
    cabinet.kernel.observation.recorder.start()
    op.ok("run")
    op.advance(1.2)
    op.ok("stop")
    op.wait_state(State.IDLE, 2.0)
    _, stopped, _, _ = setpoints(cabinet)
    assert cabinet.kernel.supervisor.program_state == "stopped"
    assert tcp_path_distance(stopped, free).max() < 1e-5
    v = np.diff(stopped, axis=0) / cabinet.period
    assert np.all(np.abs(np.diff(v, axis=0) / cabinet.period).max(axis=0) <= cabinet.robot.limits.acceleration)
    q = cabinet.kernel.supervisor.q_cmd.copy()
    op.advance(0.3)
    np.testing.assert_allclose(cabinet.kernel.supervisor.q_cmd, q)
    assert not op.cmd("continue").ok               # aborted, not held
    op.ok("run")                                   # starts again from the top
    assert op.state() == State.RUNNING


@pytest.mark.parametrize("held_first", [False, True])
def test_stop_ends_a_program_waiting_for_an_input(cabinet, op, held_first):
    # A stop during WAIT (the robot stands) ends the run at once, whether it runs or is held;
    # it never stays "stopping" with nothing left to stop.
    op.start("waits")
    assert op.until(lambda: op.ok("get_state")["waiting_for"] == "DI[3]=ON", 10)
    if held_first:
        op.ok("hold")
        op.advance(0.1)
    op.ok("stop")
    op.wait_state(State.IDLE, 0.5)
    snap = op.ok("get_state")
    assert snap["program_state"] == "stopped" and snap["waiting_for"] is None
    assert not cabinet.kernel.io.outputs[3] and not cabinet.kernel.io.outputs[4]   # neither branch ran
    assert not op.cmd("continue").ok                                   # aborted, not held
    op.ok("run")                                                       # starts again from the top
    assert op.state() == State.RUNNING


def test_refusals_name_the_command_and_a_finished_wait_keeps_the_cursor(cabinet, op):
    op.ready("T2")
    op.ok("load_program", program="waits")
    op.ok("step")                                          # MOVJ HOME
    op.wait_state(State.HELD, 10)
    op.ok("step")                                          # WAIT DI[3]=ON TIMEOUT=5s
    assert op.until(lambda: op.ok("get_state")["waiting_for"] == "DI[3]=ON", 2)
    refused = op.cmd("continue")
    assert not refused.ok and refused.error.startswith("continue needs state held")
    refused = op.cmd("run")
    assert not refused.ok and refused.error.startswith("run needs state idle")
    op.ok("set_input", index=3, value=True)
    op.wait_state(State.HELD, 1)
    assert op.ok("get_state")["line"] == 3                 # on the WAIT just done, not the MOVJ
    op.ok("continue")
    op.wait_state(State.IDLE, 2)
    assert cabinet.kernel.io.outputs[3] and not cabinet.kernel.io.outputs[4]


def test_a_mode_change_during_a_stop_lets_the_stop_end_the_run(cabinet, op):
    # Switching mode holds a running program; a program already stopping on its path goes on
    # stopping and ends stopped (it is not left held, where continue would resume it).
    op.start("fast", 0.6)
    op.ok("stop")
    op.advance(0.012)
    assert op.ok("get_state")["program_state"] == "stopping"
    op.ok("set_mode", mode="T1")
    assert op.state() == State.RUNNING
    op.wait_state(State.IDLE, 2.0)
    assert op.ok("get_state")["program_state"] == "stopped"
    assert not op.cmd("continue").ok


def test_estop_mid_motion_quick_stops_every_drive_and_needs_release_and_reset(cabinet, op):
    op.ready("AUTO", enabling=False)
    op.ok("load_program", program="moves")
    op.ok("run")
    op.advance(1.2)
    assert np.abs(cabinet.kernel.feedback.velocity).max() > 0.1
    cabinet.kernel.observation.recorder.start()
    op.ok("estop", pressed=True)
    assert op.state() == State.ESTOP
    states = set()
    assert op.until(lambda: states.update(cabinet.kernel.feedback.state) or
                    np.abs(cabinet.kernel.feedback.velocity).max() < 1e-6, 2.0)
    assert states == {"OPERATION ENABLED", "SWITCH ON DISABLED"}, "the master's own ramp, then disabled"
    op.advance(0.2)
    assert all(s == "SWITCH ON DISABLED" for s in cabinet.kernel.feedback.state)
    _, _, pos, _ = setpoints(cabinet)
    assert np.all(cabinet.robot.limits.within(pos))
    assert any(a.code == 0xFF02 for a in cabinet.kernel.alarms.active())
    # pressed: no reset, no servo on
    assert not op.cmd("reset").ok and not op.cmd("servo_on").ok
    op.ok("estop", pressed=False)
    assert op.state() == State.ESTOP and not op.cmd("servo_on").ok
    op.ok("reset")
    assert op.state() == State.SERVO_OFF
    op.ok("servo_on")
    assert op.state() == State.HELD                # the interrupted program waits for a start
    q_rest = cabinet.kernel.feedback.position.copy()
    np.testing.assert_allclose(cabinet.kernel.supervisor.q_cmd, q_rest, atol=1e-9)   # no setpoint jump
    op.advance(0.5)
    np.testing.assert_allclose(cabinet.kernel.feedback.position, q_rest, atol=1e-6)   # nothing moves
    op.ok("continue")                              # back onto the path, then to the end
    op.wait_state(State.IDLE, 20)
    assert cabinet.kernel.supervisor.program_state == "done" and cabinet.kernel.io.outputs[1]


def test_injected_drive_fault_mid_program_alarm_safe_stop_reset_continue(cabinet, op, tmp_path):
    op.ready("AUTO", enabling=False)
    op.ok("load_program", program="moves")
    op.ok("run")
    op.advance(1.2)
    op.ok("inject_fault", axis=3, kind="encoder")
    assert op.until(lambda: op.state() == State.FAULT, 0.5)
    alarms = op.ok("get_state")["alarms"]
    assert any(a["code"] == "0x7305" and a["axis"] == 3 for a in alarms)
    assert op.until(lambda: np.abs(cabinet.kernel.feedback.velocity).max() < 1e-6, 2.0)
    assert np.all(cabinet.robot.limits.within(cabinet.kernel.feedback.position))
    assert not op.cmd("continue").ok and not op.cmd("run").ok
    op.ok("reset")
    assert op.state() == State.SERVO_OFF and cabinet.kernel.alarms.active() == []
    op.ok("servo_on")
    assert op.state() == State.HELD
    op.ok("continue")
    op.wait_state(State.IDLE, 20)
    assert cabinet.kernel.supervisor.program_state == "done" and cabinet.kernel.io.outputs[1]
    np.testing.assert_allclose(cabinet.kernel.supervisor.q_cmd, np.radians([0, 0, 0, 0, 30, 0]), atol=1e-6)
    log = (tmp_path / "alarms.log").read_text()
    assert "code=0x7305 axis=3" in log and "CLEAR" in log


@pytest.mark.parametrize("kind,code,plant", [
    ("overcurrent", "0x2310", None), ("heartbeat", "0x8130", None),
    # a silenced drive: the master misses its answers to SYNC long before its heartbeat
    ("silence", "0xFF25", None),
    # a blocked axis on the inertia plant: the drive's following error (on the dynamics plant
    # the torque it builds against the block trips collision supervision first, 0xFF0B)
    ("following_error", "0x8611", "inertia")])
def test_other_faults_raise_their_alarm_and_stop(cabinet, op, kind, code):
    op.ready("AUTO", enabling=False)
    op.ok("load_program", program="moves")
    op.ok("run")
    op.advance(1.0)
    op.ok("inject_fault", axis=2, kind=kind)
    assert op.until(lambda: op.state() == State.FAULT, 1.0)
    assert any(a["code"] == code for a in op.ok("get_state")["alarms"])
    # every drive that still answers comes to rest (a silenced one reports nothing new)
    assert op.until(lambda: np.abs(cabinet.kernel.feedback.velocity[cabinet.kernel.feedback.fresh]).max() < 1e-6, 2.0)
    op.ok("reset")
    op.ok("servo_on")
    op.ok("continue")
    op.wait_state(State.IDLE, 20)
    assert cabinet.kernel.supervisor.program_state == "done"


def test_stop_after_a_fault_off_the_path_ends_the_run_where_the_robot_stands(cabinet, op):
    # The drives stopped the robot off its path; a stop then must not pull the setpoint back
    # to the path (a jump of the whole stopping distance in one period).
    op.start("moves", 1.0, mode="AUTO")
    op.ok("inject_fault", axis=2, kind="overcurrent")
    assert op.until(lambda: op.state() == State.FAULT, 1.0)
    op.advance(0.5)
    op.ok("reset")
    op.ok("servo_on")
    assert op.ok("get_state")["program_state"] == "interrupted"
    stop_where_the_robot_stands(op)


def test_run_from_a_line_approaches_first(cabinet, op):
    op.ready("AUTO", enabling=False)
    op.ok("load_program", program="moves")
    op.ok("run", from_line=4)                      # MOVL B: approach B, then SET, WAIT, MOVJ HOME
    t0 = cabinet.time
    assert op.until(lambda: np.linalg.norm(cabinet.robot.fk(cabinet.kernel.supervisor.q_cmd)[:3, 3] * 1e3
                                           - [385, -150, 554.378]) < 0.01, 20)
    assert not cabinet.kernel.io.outputs[1]
    op.wait_state(State.IDLE, 20)
    assert cabinet.kernel.io.outputs[1] and cabinet.time - t0 > 0.2
    np.testing.assert_allclose(cabinet.kernel.supervisor.q_cmd, np.radians([0, 0, 0, 0, 30, 0]), atol=1e-6)
    assert math.isfinite(cabinet.time)


def test_servo_off_while_held_keeps_the_program_and_servo_on_returns_to_held(cabinet, op):
    _, free, _, _ = run_program(op)
    cabinet.kernel.io.set_output(2, False)
    cabinet.kernel.observation.recorder.start()
    op.ok("run")
    op.advance(1.0)
    op.ok("hold")
    assert op.until(lambda: np.abs(cabinet.kernel.feedback.velocity).max() < 1e-6, 2.0)
    op.advance(0.2)
    op.ok("servo_off")
    assert op.state() == State.SERVO_OFF
    op.advance(0.2)
    op.ok("servo_on")
    assert op.state() == State.HELD
    op.ok("continue")
    op.wait_state(State.IDLE, 20)
    _, held, _, _ = setpoints(cabinet)
    assert cabinet.kernel.supervisor.program_state == "done"
    assert tcp_path_distance(held, free).max() < 1e-5
