"""The torque a plan needs, per move and joint, as a share of the drives' peak; `controller plan` prints it."""

import numpy as np
import pytest

from controller.cli import main
from controller.planner.requests import JointTarget, MoveJ
from controller.planner.torque import torque_peaks
from controller.robot.dynamics import Payload


def test_a_payload_raises_the_peaks_and_an_overload_is_named(robot, planner):
    a = JointTarget(np.radians([0, -60, 60, 0, 30, 0]), "A")
    b = JointTarget(np.radians([90, 10, 20, 90, 60, 90]), "B")
    traj = planner.plan([MoveJ(target=a, velocity=1.0), MoveJ(target=b, velocity=1.0)], robot.home)
    empty = torque_peaks(robot, traj)
    loaded = torque_peaks(robot, traj, [Payload.of(4.0, (0, 0, 0.06))] * 2)
    assert empty.share.shape == (2, 6) and np.all(empty.share > 0)
    assert np.all(loaded.share[:, 1:3] > empty.share[:, 1:3])       # shoulder and elbow carry it
    assert loaded.overall.max() < 1.0 and loaded.over() == []        # 4 kg at full speed: feasible
    heavy = torque_peaks(robot, traj, [Payload.of(60.0, (0, 0, 0.5))] * 2)
    assert heavy.over() and {j for _, j, _ in heavy.over()} & {1, 2}


def test_controller_plan_prints_the_peaks_and_warns_of_an_overload(tmp_path, capsys):
    prog = tmp_path / "heavy.prg"
    prog.write_text("PROGRAM heavy\n  LOAD(60, 0, 0, 500)\n  MOVJ A VJ=100%\n  MOVJ B VJ=100%\nEND\nPOINTS\n"
                    "  A = JOINT(0, -60, 60, 0, 30, 0)\n  B = JOINT(90, 10, 20, 90, 60, 90)\n")
    assert main(["plan", str(prog), "--out", str(tmp_path / "t.txt")]) == 0
    out, err = capsys.readouterr()
    assert "torque peaks (% of each joint's peak torque, with the program's LOAD): J1 " in out
    assert "warning: MOVJ" in err and "of its peak torque: the drive saturates" in err
