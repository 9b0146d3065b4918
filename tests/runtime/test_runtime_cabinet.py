"""The cabinet through its in-process API (lockstep): states, modes, enabling, jog, control, I/O."""

import math

import numpy as np
import pytest

from controller.runtime.kernel.states import State

from runtime_helpers import MOVES, Operator


def log_texts(session):
    out = []
    q = session.events()
    while not q.empty():
        e = q.get_nowait()
        if e.kind == "log":
            out.append(e.data["text"])
    return out


def test_boot_servo_on_off_and_every_transition_logged(cabinet, op):
    assert op.state() == State.SERVO_OFF
    snap = op.ok("get_state")
    assert snap["state"] == "servo_off" and not snap["servo"]
    assert [d["state"] for d in snap["drives"]] == ["SWITCH_ON_DISABLED"] * 6
    op.ok("servo_on")
    assert op.state() == State.IDLE
    snap = op.ok("get_state")
    assert snap["servo"] and snap["drives"][0]["state"] == "OPERATION_ENABLED"
    np.testing.assert_allclose(snap["joints"], [0, 0, 0, 0, 30, 0], atol=1e-3)
    op.ok("servo_off")
    assert op.state() == State.SERVO_OFF
    texts = log_texts(op.s)
    assert "servo_off -> idle: servo on: drives enabled" in texts
    assert "idle -> servo_off: servo off: drives disabled" in texts
    assert [t.target for t in cabinet.kernel.machine.log] == [State.SERVO_OFF, State.IDLE, State.SERVO_OFF]


def test_state_events_come_at_20_hz_of_controller_time(cabinet, op):
    op.ok("servo_on")
    while not op.s.events().empty():
        op.s.events().get_nowait()
    op.advance(1.0)
    states = []
    while not op.s.events().empty():
        e = op.s.events().get_nowait()
        if e.kind == "state":
            states.append(e.data)
    assert len(states) >= 20
    keys = {"time", "state", "mode", "override", "servo", "enabling", "estop", "program", "line",
            "program_state", "joints", "joint_velocities", "pose", "tcp_speed", "inputs", "outputs",
            "alarms", "drives", "bus"}
    assert keys <= set(states[-1])
    assert len(states[-1]["inputs"]) == 16 and len(states[-1]["drives"]) == 6
    assert states[-1]["bus"]["cycles"] > 200


def test_commands_that_change_anything_need_control(cabinet):
    observer = cabinet.connect()
    assert observer.command("get_state").ok
    assert observer.command("list_programs").data["programs"] == ["fast", "moves", "waits"]
    reply = observer.command("servo_on")
    assert not reply.ok and "needs control" in reply.error and "take_control" in reply.error
    assert cabinet.kernel.machine.state == State.SERVO_OFF
    reply = observer.command("set_input", index=1, value=True)
    assert not reply.ok and not cabinet.kernel.io.inputs[0]


def test_control_handover_needs_force_and_stops_motion(cabinet, op):
    op.ready("T2")
    op.ok("jog", frame="joint", axis=1, direction=1)
    op.advance(0.1)
    assert op.state() == State.JOGGING
    other = cabinet.connect()
    reply = other.command("take_control")
    assert not reply.ok and "force=true" in reply.error
    assert other.command("take_control", force=True).ok
    assert cabinet.kernel.enabling.state.value == "released"
    op.hold_enabling = False
    assert op.until(lambda: op.state() == State.IDLE, 0.3)
    assert not op.cmd("jog", frame="joint", axis=1, direction=1).ok   # the old pendant lost control
    assert any(a["code"] == "0xFF07" for a in other.command("get_state").data["alarms"])


def test_losing_the_controlling_session_stops_a_program(cabinet, op):
    op.ready("T2")
    op.ok("load_program", program="moves")
    op.ok("run")
    op.advance(0.5)
    assert op.state() == State.RUNNING
    op.s.close()
    op.hold_enabling = False
    assert op.state() == State.HELD
    cabinet.run_until(lambda: np.abs(cabinet.kernel.feedback.velocity).max() < 1e-6, 2.0)
    q = cabinet.kernel.feedback.position.copy()
    cabinet.advance(0.5)
    np.testing.assert_allclose(cabinet.kernel.feedback.position, q, atol=1e-9)


def test_auto_forbids_jogging_and_t1_t2_need_the_enabling_switch(cabinet, op):
    op.ready("AUTO", enabling=False)
    reply = op.cmd("jog", frame="joint", axis=1, direction=1)
    assert not reply.ok and "not allowed in AUTO" in reply.error
    op.ok("set_mode", mode="T1")
    reply = op.cmd("jog", frame="joint", axis=1, direction=1)
    assert not reply.ok and "enabling switch" in reply.error
    op.ok("load_program", program="moves")
    reply = op.cmd("run")
    assert not reply.ok and "enabling switch" in reply.error
    assert op.state() == State.IDLE
    op.ok("enabling", state="panic")
    assert not op.cmd("run").ok
    op.enable()
    op.ok("run")
    assert op.state() == State.RUNNING


def test_enabling_watchdog_holds_a_program_in_t2(cabinet, op):
    op.ready("T2")
    op.ok("load_program", program="moves")
    op.ok("run")
    op.advance(0.5)
    op.hold_enabling = False        # the pendant stops refreshing
    t_last = op.last_refresh
    assert op.until(lambda: op.state() == State.HELD, 0.5)
    assert 0.25 <= cabinet.time - t_last <= 0.25 + 2 * cabinet.period
    assert cabinet.kernel.enabling.state.value == "released"


def test_releasing_the_enabling_switch_holds_and_auto_ignores_it(cabinet, op):
    op.ready("T2")
    op.ok("load_program", program="moves")
    op.ok("run")
    op.advance(0.3)
    op.release()
    assert op.state() == State.HELD
    op.ok("stop")
    op.wait_state(State.IDLE)
    op.ok("set_mode", mode="AUTO")
    op.ok("run")
    op.advance(0.3)
    op.ok("enabling", state="panic")
    assert op.state() == State.RUNNING


def test_changing_mode_stops_motion(cabinet, op):
    op.ready("T2")
    op.ok("load_program", program="moves")
    op.ok("run")
    op.advance(0.5)
    op.ok("set_mode", mode="AUTO")
    assert op.state() == State.HELD and cabinet.kernel.mode.value == "AUTO"
    op.ok("set_mode", mode="T1")
    op.ok("jog_stop")     # harmless when not jogging
    op.ok("continue")
    assert op.state() == State.RUNNING
    op.ok("jog_stop")
    assert op.state() == State.RUNNING


def test_continuous_jog_watchdog_stops_within_200_ms(cabinet, op):
    op.ready("T1")
    q0 = cabinet.kernel.feedback.position.copy()
    t_last = None
    for _ in range(5):               # the pendant repeats the jog every 0.05 s
        op.ok("jog", frame="joint", axis=2, direction=-1, speed=100)
        t_last = cabinet.time
        op.advance(0.05)
    assert op.state() == State.JOGGING
    rec = []
    op.until(lambda: rec.append((cabinet.time, cabinet.kernel.supervisor.q_cmd.copy())) or op.state() == State.IDLE, 1.0)
    t = np.array([r[0] for r in rec])
    q = np.array([r[1] for r in rec])
    moving = np.flatnonzero(np.abs(np.diff(q, axis=0)).max(axis=1) > 1e-12)
    last_move = t[moving[-1] + 1]
    assert last_move <= t_last + 0.2 + 1e-9
    assert op.state() == State.IDLE
    assert cabinet.kernel.feedback.position[1] < q0[1] - math.radians(0.5)


def test_jog_stop_and_incremental_jog(cabinet, op):
    op.ready("T1")
    q0 = cabinet.kernel.supervisor.q_cmd.copy()
    op.ok("jog", frame="joint", axis=4, direction=1, mode="incremental", step=2.0, speed=50)
    op.wait_state(State.IDLE, 2.0)
    assert math.degrees(cabinet.kernel.supervisor.q_cmd[3] - q0[3]) == pytest.approx(2.0, abs=1e-9)
    T0 = cabinet.robot.fk(cabinet.kernel.supervisor.q_cmd)
    op.ok("jog", frame="world", axis="z", direction=-1, mode="incremental", step=5.0)
    op.wait_state(State.IDLE, 2.0)
    dz = (cabinet.robot.fk(cabinet.kernel.supervisor.q_cmd)[2, 3] - T0[2, 3]) * 1e3
    assert dz == pytest.approx(-5.0, abs=1e-6)
    op.ok("jog", frame="tool", axis="x", direction=1)
    op.advance(0.1)
    op.ok("jog_stop")
    op.wait_state(State.IDLE, 0.2)


def test_teach_stores_the_current_pose_atomically(cabinet, op, programs):
    op.ready("T1")
    op.ok("jog", frame="joint", axis=1, direction=1, mode="incremental", step=10.0)
    op.wait_state(State.IDLE, 3.0)
    data = op.ok("teach", program="moves", point="TAUGHT")
    assert data["entry"].startswith("TAUGHT = CART(")
    joints = [float(v) for v in data["entry"].split("JOINT(")[1].rstrip(")").split(",")]
    np.testing.assert_allclose(joints, [10, 0, 0, 0, 30, 0], atol=1e-4)
    text = (programs / "moves.prg").read_text()
    added = [ln for ln in text.splitlines() if ln not in MOVES.splitlines()]
    assert added == ["  " + data["entry"]]                    # one line added, every other kept
    assert text.replace("  " + data["entry"] + "\n", "") == MOVES
    assert op.ok("check_program", program="moves")["errors"] == []
    reply = op.cmd("teach", program="../etc", point="X")
    assert not reply.ok and "not valid" in reply.error


def test_program_files_through_the_api(cabinet, op, programs):
    data = op.ok("read_program", program="moves")
    assert data["text"].startswith("PROGRAM moves")
    bad = "PROGRAM broken\n  MOVL NOWHERE V=100mm/s\nEND\n"
    saved = op.ok("save_program", program="broken", text=bad)
    assert (programs / "broken.prg").read_text() == bad and saved["errors"]
    err = saved["errors"][0]
    assert err["line"] == 2 and set(err) == {"file", "line", "column", "message", "source_line", "caret"}
    reply = op.cmd("load_program", program="broken")
    assert not reply.ok and "has errors" in reply.error
    assert op.ok("check_program", text=bad)["errors"][0]["line"] == 2
    assert not op.cmd("read_program", program="missing").ok


def test_virtual_io_and_wait_for_an_input(cabinet, op):
    op.ready("AUTO", enabling=False)
    op.ok("load_program", program="waits")
    op.ok("run")
    op.advance(1.5)
    snap = op.ok("get_state")
    assert snap["state"] == "running" and snap["waiting_for"] and snap["line"] == 3
    op.ok("set_input", index=3, value=True)
    op.wait_state(State.IDLE, 1.0)
    assert cabinet.kernel.io.outputs[3] and not cabinet.kernel.io.outputs[4]
    op.ok("set_input", index=3, value=False)
    op.ok("run")
    op.wait_state(State.IDLE, 8.0)
    assert cabinet.kernel.io.outputs[4]        # timed out: the ELSE branch was not taken


def test_set_override_is_validated_and_reported(cabinet, op):
    assert not op.cmd("set_override", percent=0).ok
    op.ok("set_override", percent=35)
    assert op.ok("get_state")["override"] == 35


def test_operator_helper_keeps_enabling(cabinet):
    o = Operator(cabinet)
    o.ready("T1")
    o.advance(1.0)
    assert cabinet.kernel.enabling.enabled


def test_jog_into_a_joint_limit_stops_with_a_message(cabinet, op):
    op.ready("T2")
    upper = math.degrees(cabinet.robot.limits.upper[4])          # J5: 200 deg
    op.ok("save_program", program="near", text="PROGRAM near\n  MOVJ N VJ=50% FINE\nEND\n\nPOINTS\n"
          f"  N = JOINT(0, 0, 0, 0, {upper - 3:g}, 0)\n")
    op.ok("load_program", program="near")
    op.ok("run")
    op.wait_state(State.IDLE, 10.0)
    for _ in range(60):                                          # hold the key for up to 3 s
        op.cmd("jog", frame="joint", axis=5, direction=1)
        op.advance(0.05)
        if op.state() == State.IDLE:
            break
    op.wait_state(State.IDLE, 1.0)
    snap = op.ok("get_state")
    assert "J5 is at its upper limit" in snap["message"]
    assert upper - 1.0 < snap["joints"][4] < upper
    assert any(a["code"] == "0xFF05" and a["severity"] == "info" for a in snap["alarms"])
    reply = op.cmd("jog", frame="joint", axis=5, direction=1)
    assert not reply.ok and "jog the other way" in reply.error
