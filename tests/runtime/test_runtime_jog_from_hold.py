"""Jogging during a program stop (T1/T2), as on a vendor pendant: the program stays, off its
path; continue first returns to where it was held, then goes on along the same path."""

import numpy as np

from controller.runtime.kernel.states import State
from runtime_helpers import tcp_path_distance
from test_runtime_program_run import run_program, setpoints, stop_where_the_robot_stands


def jog_away(op, seconds=0.4):
    for _ in range(int(seconds / 0.05)):
        op.ok("jog", frame="joint", axis=1, direction=1)
        op.advance(0.05)
    op.until(lambda: op.state() != State.JOGGING, 2.0)


def test_a_jog_from_a_held_program_returns_to_the_path_on_continue(cabinet, op):
    _, free, _, _ = run_program(op, mode="T2")            # the path without any stop
    cabinet.kernel.observation.recorder.start()
    op.ok("run")
    op.advance(1.0)
    op.ok("hold")
    assert op.until(lambda: np.abs(cabinet.kernel.feedback.velocity).max() < 1e-6, 2.0)
    q_held = cabinet.kernel.supervisor.q_cmd.copy()
    jog_away(op)
    assert op.state() == State.HELD
    snap = op.ok("get_state")
    assert snap["program_state"] == "interrupted"
    assert snap["hold_reason"] == "jogged off the path (continue returns)"
    assert np.degrees(cabinet.kernel.supervisor.q_cmd[0] - q_held[0]) > 1.0      # the jog moved axis 1
    refused = op.cmd("step_back")
    assert not refused.ok and "continue or step first" in refused.error
    op.ok("continue")
    assert op.until(lambda: np.max(np.abs(cabinet.kernel.supervisor.q_cmd - q_held)) < 1e-9, 10)   # back first
    op.wait_state(State.IDLE, 30)
    assert cabinet.kernel.supervisor.program_state == "done"
    _, moved, _, _ = setpoints(cabinet)
    back = np.flatnonzero(np.max(np.abs(moved - q_held), axis=1) < 1e-5)[-1]   # (increments)
    assert tcp_path_distance(moved[back:], free).max() < 1e-5  # the rest on the same path


def test_a_jog_from_a_held_wait_returns_before_the_wait_goes_on(cabinet, op):
    op.start("waits")
    assert op.until(lambda: op.ok("get_state")["waiting_for"] == "DI[3]=ON", 10)
    q_wait = cabinet.kernel.supervisor.q_cmd.copy()
    op.ok("hold")
    jog_away(op)
    op.ok("continue")
    op.ok("set_input", index=3, value=True)               # the WAIT is satisfied at once ...
    op.advance(0.1)
    assert not cabinet.kernel.io.outputs[3]                      # ... but only counts back on the path
    op.wait_state(State.IDLE, 20)
    np.testing.assert_allclose(cabinet.kernel.supervisor.q_cmd, q_wait, atol=1e-9)
    assert cabinet.kernel.io.outputs[3] and not cabinet.kernel.io.outputs[4]


def test_a_jog_from_a_held_program_is_refused_in_auto_and_while_it_still_stops(cabinet, op):
    op.start("fast", 0.6)
    op.ok("hold")
    refused = op.cmd("jog", frame="joint", axis=1, direction=1)
    assert not refused.ok and "still stopping on its path" in refused.error
    assert op.until(lambda: not cabinet.kernel.supervisor.run.moving, 2.0)
    op.ok("set_mode", mode="AUTO")
    refused = op.cmd("jog", frame="joint", axis=1, direction=1)
    assert not refused.ok and op.state() == State.HELD
    assert op.ok("get_state")["program_state"] == "held"          # nothing left the path


def test_stop_after_a_jog_from_a_held_program_ends_it_where_the_robot_stands(cabinet, op):
    op.start("moves", 1.0)
    op.ok("hold")
    assert op.until(lambda: not cabinet.kernel.supervisor.run.moving, 2.0)
    jog_away(op)
    stop_where_the_robot_stands(op)
