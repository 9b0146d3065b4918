"""step_back on the cabinet: back over executed motions on the very samples they were executed
on, at reduced speed, and forward again with step / continue."""

import numpy as np

from controller.runtime.kernel.states import State
from runtime_helpers import tcp_path_distance

FOUR = """\
PROGRAM four
  MOVJ HOME VJ=50% FINE
  MOVL A V=250mm/s FINE
  MOVL B V=250mm/s FINE
  MOVL C V=250mm/s FINE
  MOVJ HOME VJ=50% FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  A = CART(385, 150, 654.378, -150, 0, -90)
  B = CART(385, -150, 554.378, -150, 0, -90)
  C = CART(450, -150, 454.378, -150, 0, -90)
"""

BLENDED = FOUR.replace("PROGRAM four", "PROGRAM blended").replace("FINE\n  MOVL B", "Z=30mm\n  MOVL B").replace("FINE\n  MOVL C", "Z=30mm\n  MOVL C")


def _setpoints(cabinet, op, command, **args):
    """Send ``command`` and run to HELD, recording every setpoint; (M, 6) [rad]."""
    out = []
    op.ok(command, **args)
    op.until(lambda: out.append(cabinet.kernel.supervisor.q_cmd.copy()) or cabinet.kernel.machine.state == State.HELD, 60.0)
    assert cabinet.kernel.machine.state == State.HELD
    return np.array(out)


def _planned(cabinet):
    return np.concatenate([np.asarray(t.q) for t in cabinet.trajectories])


def test_back_over_three_motions_and_forward_again_retraces_the_same_joint_path(cabinet, op, programs):
    (programs / "four.prg").write_text(FOUR)
    op.ready("T2")
    op.ok("load_program", program="four")
    ends = []
    for _ in range(4):                              # MOVJ HOME, MOVL A, MOVL B, MOVL C
        ends.append(_setpoints(cabinet, op, "step")[-1])
    path = _planned(cabinet)
    lines = []
    back = []
    for _ in range(3):
        assert cabinet.snapshot()["program_state"] == "held"
        reply = op.ok("step_back")
        lines.append(reply["line"])
        seg = []
        op.until(lambda: seg.append(cabinet.kernel.supervisor.q_cmd.copy()) or cabinet.kernel.machine.state == State.HELD, 60.0)
        back.append(np.array(seg))
    assert lines == [5, 4, 3]
    # landed on the end of the motion before each one stepped over: C -> B -> A -> HOME
    for seg, end in zip(back, (ends[2], ends[1], ends[0])):
        np.testing.assert_allclose(seg[-1], end, atol=1e-9)
    forward = [_setpoints(cabinet, op, "step") for _ in range(3)]
    for seg, end in zip(forward, (ends[1], ends[2], ends[3])):
        np.testing.assert_allclose(seg[-1], end, atol=1e-9)
    for seg in back + forward:
        assert tcp_path_distance(seg, path).max() < 1e-6, "off the planned joint path"
    # backward at reduced speed: it takes longer than the way forward did
    assert len(back[0]) > 1.5 * len(forward[2])
    op.ok("continue")
    op.wait_state(State.IDLE, 60.0)
    assert cabinet.kernel.supervisor.program_state == "done"


def test_step_back_inside_one_blended_batch_stops_at_each_instruction(cabinet, op, programs):
    (programs / "blended.prg").write_text(BLENDED)
    op.ready("T2")
    op.ok("load_program", program="blended")
    op.ok("run")
    op.until(lambda: cabinet.snapshot()["line"] == 5, 60.0)
    op.ok("hold")
    reply = op.cmd("step_back")
    assert not reply.ok and "still stopping" in reply.error
    op.until(lambda: not cabinet.kernel.run.moving, 5.0)
    path = _planned(cabinet)
    seen = []
    for _ in range(3):
        reply = op.ok("step_back")
        seen.append(reply["line"])
        seg = []
        op.until(lambda: seg.append(cabinet.kernel.supervisor.q_cmd.copy()) or cabinet.kernel.machine.state == State.HELD, 60.0)
        assert tcp_path_distance(np.array(seg), path).max() < 1e-6
    assert seen == [5, 4, 3]
    assert cabinet.snapshot()["line"] == 3
    fwd = _setpoints(cabinet, op, "step")           # one instruction forward: held at line 4's start
    assert tcp_path_distance(fwd, path).max() < 1e-6
    assert cabinet.snapshot()["line"] == 4


def test_step_back_is_refused_in_auto_without_history_and_while_running(cabinet, op, programs):
    (programs / "four.prg").write_text(FOUR)
    op.ready("T2")
    op.ok("load_program", program="four")
    reply = op.cmd("step_back")
    assert not reply.ok and "held" in reply.error
    _setpoints(cabinet, op, "step")
    reply = op.cmd("step_back")                     # the first motion is executed: back over it
    assert reply.ok, reply.error
    op.until(lambda: cabinet.kernel.machine.state == State.HELD, 30.0)
    reply = op.cmd("step_back")
    assert not reply.ok and "nothing to step back over" in reply.error
    op.ok("set_mode", mode="AUTO")
    reply = op.cmd("step_back")
    assert not reply.ok and "T1 and T2" in reply.error


def test_a_step_back_holds_and_stops_on_the_path_like_a_step(cabinet, op, programs):
    (programs / "four.prg").write_text(FOUR)
    op.ready("T2")
    op.ok("load_program", program="four")
    for _ in range(3):
        _setpoints(cabinet, op, "step")
    path = _planned(cabinet)
    op.ok("step_back")
    op.advance(0.3)
    op.ok("hold")
    seg = []
    op.until(lambda: seg.append(cabinet.kernel.supervisor.q_cmd.copy()) or not cabinet.kernel.run.moving, 5.0)
    assert cabinet.snapshot()["program_state"] == "held"
    assert tcp_path_distance(np.array(seg), path).max() < 1e-6
    op.ok("stop")
    op.wait_state(State.IDLE, 5.0)
    assert cabinet.kernel.supervisor.program_state == "stopped"
    assert cabinet.snapshot()["cycle_time"]["last_complete"] is False
