"""At run time the planner keeps the torques within the drives' peaks with the load the arm
carries: a program's LOAD, or the cabinet's active load (set_load) for moves before any LOAD."""

from __future__ import annotations

import itertools
import os

import numpy as np
import pytest

from controller.robot.dynamics import ArmDynamics, Payload, friction_torque, inverse_dynamics
from controller.runtime import VirtualController
from controller.runtime.service.run_to_end import run_to_end

_channels = itertools.count()

PROGRAM = """PROGRAM {name}
{load}  MOVJ A VJ=100% FINE
  MOVJ B VJ=100% FINE
END
POINTS
  A = JOINT(0, -60, 60, 0, 30, 0)
  B = JOINT(90, 10, 20, 90, 60, 90)
"""
HEAVY = Payload.of(30.0, (0.0, 0.0, 0.2))       # 30 kg, 200 mm out on the flange


def peak_share(robot, traj, payload) -> float:
    dyn = ArmDynamics.of_robot(robot, payload)
    tau = inverse_dynamics(dyn, traj.q, traj.qd, traj.qdd)
    tau = tau + friction_torque(traj.qd, dyn.viscous, dyn.coulomb, dyn.efficiency, tau)
    return float((np.abs(tau) / np.array([j.drive.peak_torque * j.gear_ratio for j in robot.joints])).max())


@pytest.fixture
def cabinet(tmp_path):
    made = []

    def make(program: str):
        (tmp_path / "heavy.prg").write_text(program, encoding="utf-8")
        # the inertia-only plant: these runs are about the planner's slow-down with the LOAD the
        # controller believes; on the dynamics plant a 30 kg LOAD on an empty flange is (rightly)
        # a collision alarm at once
        c = VirtualController(clock="lockstep", programs_dir=tmp_path, plant="inertia",
                              channel=f"rt-torque-{os.getpid()}-{next(_channels)}")
        made.append(c)
        return c
    yield make
    for c in made:
        c.shutdown()


def test_a_programs_load_slows_its_moves_at_run_time(cabinet):
    c = cabinet(PROGRAM.format(name="heavy", load="  LOAD(30, 0, 0, 200)\n"))
    summary, plan = run_to_end(c, "heavy", timeout=120)
    assert summary.result == "done", summary.message
    assert peak_share(c.robot, plan, HEAVY) <= 1.0 + 1e-9
    assert {d.move for d in c.trajectories[0].slowed} == {0, 1}


def test_moves_without_a_load_are_planned_with_the_cabinets_active_load(cabinet):
    c = cabinet(PROGRAM.format(name="heavy", load=""))
    summary, unloaded = run_to_end(c, "heavy", timeout=120)
    assert summary.result == "done"
    assert not any(t.slowed for t in c.trajectories)          # an empty flange: full speed
    assert peak_share(c.robot, unloaded, HEAVY) > 1.1               # too fast for 30 kg
    s = c.connect()
    try:
        assert s.command("take_control").ok
        assert s.command("set_load", mass=30.0, cz=200.0).ok
        assert s.command("release_control").ok
    finally:
        s.close()
    summary, loaded = run_to_end(c, "heavy", timeout=120)
    assert summary.result == "done"
    assert peak_share(c.robot, loaded, HEAVY) <= 1.0 + 1e-9
    assert loaded.duration > 1.3 * unloaded.duration
