"""Backward stepping on the executor: the time-scaling run in reverse, one instruction at a time,
back along exactly the samples the trajectory came, and forward again."""

import numpy as np

from runtime_helpers import tcp_path_distance
import pytest

from controller.language import Interpreter, ProgramLibrary
from controller.language.actions import Motion
from controller.language.interpreter import dry_run
from controller.planner import Planner
from controller.robot import load_robot
from controller.runtime.kernel.executor import TrajectoryExecutor, rate_limits

DT = 0.004
PROGRAM = """\
PROGRAM steps
  MOVJ A VJ=40% FINE
  MOVL B V=250mm/s Z=30mm
  MOVL C V=250mm/s FINE
  MOVJ HOME VJ=40% FINE
END
POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  A = CART(385, 150, 654.378, -150, 0, -90)
  B = CART(385, -150, 554.378, -150, 0, -90)
  C = CART(450, -150, 454.378, -150, 0, -90)
"""


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """The program's one trajectory (four motions, one of them blended into the next) and the
    robot, as the runtime executes it."""
    robot = load_robot("sr4c")
    folder = tmp_path_factory.mktemp("programs")
    (folder / "steps.prg").write_text(PROGRAM)
    library = ProgramLibrary(folder, robot)
    requests = [a.request for a in dry_run(Interpreter(library.load("steps"), robot, library))
                if isinstance(a, Motion)]
    traj = Planner(robot).plan(requests, robot.home)
    lines = np.array([traj.sources[m].line for m in traj.move])
    return robot, traj, lines


def executor(robot, traj, lines):
    rate, accel = rate_limits(traj.qd, robot.limits.acceleration, robot.limits.jerk)
    return TrajectoryExecutor(traj.t - traj.t[0], traj.q, lines, rate, accel, initial_rate=1.0)


distance_to_path = tcp_path_distance


def step_to(ex, rate, stop, limit=20_000):
    """Run at ``rate`` with ``stop_at=stop`` until at rest on the stop; the setpoints."""
    out = []
    for _ in range(limit):
        out.append(ex.step(DT, rate, stop_at=stop))
        if ex.stopped and ex.tau == stop:
            return np.array(out)
    raise AssertionError(f"did not stop at tau={stop} (tau={ex.tau}, rate={ex.rate})")


def test_back_over_three_motions_and_forward_again_retraces_the_same_joint_path(planned):
    robot, traj, lines = planned
    ex = executor(robot, traj, lines)
    forward = np.array([ex.step(DT, 1.0) for _ in range(len(traj.t) - 1)])
    assert ex.done
    np.testing.assert_allclose(forward, traj.q[1:], atol=1e-12)     # the planned samples
    starts = ex.boundaries()
    assert len(starts) == 5                     # 0, the starts of lines 3, 4, 5, the end
    back, stops = [], []
    for expected_line in (5, 4, 3):
        stop = ex.previous_boundary()
        back.append(step_to(ex, -0.25, stop))
        stops.append(stop)
        assert ex.line == expected_line and ex.tau == stop
        i = int(np.flatnonzero(np.isclose(ex.t, stop))[0])
        np.testing.assert_array_equal(ex.setpoint(), traj.q[i])     # on the boundary sample
    assert stops == list(starts[3:0:-1])
    again = []
    while not ex.done:
        again.append(ex.step(DT, 0.25, stop_at=None))
    back, again = np.concatenate(back), np.array(again)
    assert distance_to_path(back, traj.q).max() < 1e-6
    assert distance_to_path(again, traj.q).max() < 1e-6
    np.testing.assert_allclose(again[-1], traj.q[-1], atol=1e-12)
    # the way back went through the same joint values the way forward did: monotonic in tau
    everything = np.concatenate([back, again])
    assert np.abs(np.diff(everything, axis=0)).max() < 0.01        # rad per period: no jump


def test_stepping_back_is_smooth_also_onto_a_stop_inside_a_blend(planned):
    robot, traj, lines = planned
    ex = executor(robot, traj, lines)
    for _ in range(len(traj.t) - 1):
        ex.step(DT, 1.0)
    assert ex.stopped                                           # at rest at the end
    # back over MOVJ HOME and MOVL C: the start of MOVL C lies in the zone of B (the TCP moves)
    stop_c = ex.previous_boundary(ex.previous_boundary())
    i = int(np.flatnonzero(np.isclose(ex.t, stop_c))[0])
    assert np.abs(traj.qd[i]).max() > 0.05                     # rad/s: not a rest point
    q = step_to(ex, -0.5, stop_c)
    v = np.diff(q, axis=0) / DT
    acc = np.diff(v, axis=0) / DT
    assert np.all(np.abs(acc).max(axis=0) <= robot.limits.acceleration)
    assert np.abs(v[-1]).max() < 0.01                           # it came to rest on the stop
    assert ex.tau == stop_c and distance_to_path(q, traj.q).max() < 1e-9


def test_a_reversal_ramps_the_rate_through_zero(planned):
    robot, traj, lines = planned
    ex = executor(robot, traj, lines)
    rates, taus, q = [], [], []
    for r in [0.6] * 300 + [-0.6] * 300:
        q.append(ex.step(DT, r))
        rates.append(ex.rate)
        taus.append(ex.tau)
    rates = np.array(rates)
    assert rates[-1] == pytest.approx(-0.6) and taus[-1] < max(taus)
    assert np.abs(np.diff(rates)).max() <= ex.ramp.rate * DT + 1e-12   # continuous, bounded
    assert distance_to_path(np.array(q), traj.q).max() < 1e-9


def test_going_back_stops_at_the_first_sample(planned):
    robot, traj, lines = planned
    ex = executor(robot, traj, lines)
    for _ in range(200):
        ex.step(DT, 1.0)
    for _ in range(5000):
        ex.step(DT, -1.0)
        if ex.at_start:
            break
    assert ex.at_start and ex.stopped and ex.tau == 0.0
    np.testing.assert_array_equal(ex.setpoint(), traj.q[0])
    np.testing.assert_array_equal(ex.step(DT, -1.0), traj.q[0])       # and stays there
    ex.step(DT, 1.0)
    assert ex.tau > 0.0                                                  # forward again


def test_a_hold_while_braking_onto_a_stop_still_lands_on_it(planned):
    robot, traj, lines = planned
    ex = executor(robot, traj, lines)
    stop = ex.boundaries()[2]                   # the start of MOVL C, in the zone of B
    for _ in range(5000):
        ex.step(DT, 1.0, stop_at=stop)
        if ex.braking:
            break
    assert ex.braking
    for _ in range(2000):
        ex.step(DT, 0.0, stop_at=stop)
        if ex.stopped:
            break
    assert ex.tau == stop and ex.stopped


def test_onto_a_fine_point_the_path_itself_stops_at_the_planned_timing(planned):
    robot, traj, lines = planned
    ex = executor(robot, traj, lines)
    stop = ex.next_boundary()                   # the end of MOVJ A: a FINE point, at rest
    q = step_to(ex, 1.0, stop)
    i = int(np.flatnonzero(np.isclose(ex.t, stop))[0])
    np.testing.assert_allclose(q, traj.q[1:i + 1], atol=1e-12)     # exactly the planned samples
    # onto the start of MOVL C, inside the zone of B, it has to brake (and is slower than planned)
    ex = executor(robot, traj, lines)
    stop_c = ex.boundaries()[2]
    seen_braking = False
    for _ in range(5000):
        ex.step(DT, 1.0, stop_at=stop_c)
        seen_braking |= ex.braking
        if ex.stopped and ex.tau == stop_c:
            break
    assert seen_braking and ex.tau == stop_c
