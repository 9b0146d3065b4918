"""Moves that cannot be followed are refused before any motion, naming the move and the place."""

from __future__ import annotations

import numpy as np
import pytest

from controller.errors import ControllerError, PlanningError
from controller.planner import CartesianTarget, JointTarget, MoveC, MoveJ, MoveL, SourceRef

from planner_helpers import cart


def _src(line, text):
    return SourceRef("cell.prg", line, 3, text)


def test_unreachable_target_names_the_move(robot, planner, q_start):
    far = cart(robot, q_start, dx=900, name="FAR")
    reqs = [MoveL(target=cart(robot, q_start, dz=20), speed=0.1, source=_src(4, "MOVL P1")),
            MoveL(target=far, speed=0.1, source=_src(5, "MOVL FAR V=100mm/s"))]
    with pytest.raises(PlanningError) as err:
        planner.plan(reqs, q_start)
    e = err.value
    assert e.reason == "unreachable"
    assert isinstance(e, ControllerError)
    assert "cell.prg:5:3" in str(e) and "MOVL FAR" in str(e)
    assert e.position is not None and 0.0 < e.fraction < 1.0
    # nothing was produced: the generator raises before the first chunk
    gen = planner.iter_plan(reqs[1:], q_start)
    with pytest.raises(PlanningError):
        next(gen)


def test_movj_to_unreachable_pose(robot, planner, q_start):
    far = cart(robot, q_start, dx=900, name="FAR")
    with pytest.raises(PlanningError) as err:
        planner.plan([MoveJ(target=far, source=_src(7, "MOVJ FAR"))], q_start)
    assert err.value.reason == "unreachable" and "MOVJ FAR" in str(err.value)


def test_movj_joint_target_beyond_limit(robot, planner, q_start):
    q = q_start.copy()
    q[2] = np.radians(170)          # joint 3 allows -70 .. 160 deg
    with pytest.raises(PlanningError) as err:
        planner.plan([MoveJ(target=JointTarget(q, "BAD"), source=_src(2, "MOVJ BAD"))], q_start)
    assert err.value.reason == "joint_limit" and err.value.joint == 3


def test_path_through_a_joint_limit(robot, planner):
    # Table 2's P1 joints are in the back configuration, where a line to P4 would take
    # joint 1 across its -180 deg limit (Table 2 itself jumps to +174 there).
    q1 = np.radians([-166.61, 29.83, 129.9, 0, 20.27, -103.39])
    from controller.experiment.lemniscate import taught_points
    p4 = CartesianTarget(taught_points()[3], name="P4")
    with pytest.raises(PlanningError) as err:
        planner.plan([MoveL(target=p4, speed=0.1, source=_src(9, "MOVL P4"))], q1)
    e = err.value
    assert e.reason == "joint_limit" and e.joint == 1
    assert "joint 1" in str(e) and "MOVL P4" in str(e) and "-180" in str(e)


def _shoulder_line(robot, miss):
    """A line whose wrist centre passes ``miss`` [m] from joint 1's axis, and its start joints."""
    q_s = np.radians([0, 50, -12, 0, 40, 0])
    T = robot.fk(q_s)
    w = T[:3, 3] - 0.07 * T[:3, 2]
    off = np.array([-w[0], miss - w[1], 0.0])
    A, B = T.copy(), T.copy()
    A[:3, 3] += off - [0.03, 0, 0]
    B[:3, 3] += off + [0.03, 0, 0]
    return robot.ik_nearest(A, q_s), CartesianTarget(B, name="B")


@pytest.mark.parametrize("miss", [1e-4, 1e-6])
def test_path_through_a_singularity(robot, planner, miss):
    q0, target = _shoulder_line(robot, miss)
    with pytest.raises(PlanningError) as err:
        planner.plan([MoveL(target=target, speed=0.1, source=_src(3, "MOVL B"))], q0)
    e = err.value
    assert e.reason == "singular" and e.joint is not None
    if miss >= 1e-4:
        assert e.joint == 1                       # joint 1 would swing round the axis
    assert "MOVL B" in str(e) and "singularity" in str(e) and f"joint {e.joint}" in str(e)
    assert abs(e.fraction - 0.5) < 0.02            # halfway along the line


def test_exactly_through_the_shoulder_singularity_is_followed(robot, planner):
    # crossing the axis exactly is smooth: the motion continues in the other shoulder branch
    q0, target = _shoulder_line(robot, 0.0)
    traj = planner.plan([MoveL(target=target, speed=0.1)], q0)
    assert np.linalg.norm(robot.fk(traj.q[-1])[:3, 3] - target.pose[:3, 3]) <= 1e-6


def test_invalid_requests(robot, planner, q_start):
    a = cart(robot, q_start, dy=50)
    b = cart(robot, q_start, dy=100)
    with pytest.raises(PlanningError, match="one line") as err:
        planner.plan([MoveC(via=a, target=b, speed=0.1, source=_src(6, "MOVC A B"))], q_start)
    assert err.value.reason == "invalid"
    with pytest.raises(PlanningError, match="V must be"):
        planner.plan([MoveL(target=a, speed=0.0)], q_start)
    with pytest.raises(ValueError, match="override"):
        planner.plan([MoveL(target=a, speed=0.1)], q_start, override=1.5)


def test_exactly_through_the_wrist_singularity_is_followed(robot, planner):
    # The flange circles the wrist centre about joint 5's axis while turning with it: joint 5
    # crosses 90 deg (the SR4C's wrist singularity, -90 deg offset) and joints 4 and 6 hold.
    qa = np.radians([10, -20, 30, 30, 80, 20])
    qv = qa.copy()
    qv[4] = np.radians(90)
    qb = qa.copy()
    qb[4] = np.radians(100)
    T = robot.fk(np.array([qa, qv, qb]))
    traj = planner.plan([MoveC(via=CartesianTarget(T[1]), target=CartesianTarget(T[2], "B"),
                               speed=0.05)], qa)
    assert np.max(np.abs(traj.q[-1] - qb)) < 1e-6
    assert np.max(np.abs(traj.q[:, [0, 1, 2, 3, 5]] - qa[[0, 1, 2, 3, 5]])) < 1e-6
    q5 = np.degrees(traj.q[:, 4])
    assert q5.min() < 90 < q5.max() and np.all(np.diff(q5) >= -1e-9)
