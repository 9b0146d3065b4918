"""The snapshot's drive rows and payload: torque as % of rated (0x6077 / 10), the holding brake as
the drives report it on the bus, the active payload."""

from __future__ import annotations

import itertools
import os

import pytest

from controller.runtime import VirtualController
from runtime_helpers import Operator

_channels = itertools.count()


@pytest.fixture
def dynamics(tmp_path):
    c = VirtualController(clock="lockstep", programs_dir=tmp_path, channel=f"rt-rows-{os.getpid()}-{next(_channels)}",
                          drive_options={"plant": "dynamics"})
    yield c
    c.shutdown()


def drive_set(c):
    return c.port.cell.plant


def test_torque_is_the_drives_0x6077_as_percent_of_rated_and_the_brakes_follow_the_servo(dynamics):
    c = dynamics
    op = Operator(c)
    op.advance(0.1)
    rows = op.ok("get_state")["drives"]
    assert [r["brake"] for r in rows] == ["closed"] * 6
    op.ok("servo_on")                             # returns once the brakes have opened
    op.advance(0.5)
    rows = op.ok("get_state")["drives"]
    assert [r["brake"] for r in rows] == ["open"] * 6
    drives = drive_set(c)
    for row, node in zip(rows, drives.nodes):
        assert row["statusword"] & (1 << 14)
        assert row["torque"] == pytest.approx(node.servo.torque / 10.0, abs=1e-9)   # per mille -> %
    assert abs(rows[1]["torque"]) > 1.0            # J2 holds the arm against gravity
    op.ok("servo_off")
    op.advance(0.1)
    assert [r["brake"] for r in op.ok("get_state")["drives"]] == ["closed"] * 6


def test_a_brake_that_does_not_hold_reads_fault_until_reset(dynamics):
    c = dynamics
    op = Operator(c)
    op.ok("inject_fault", axis=2, kind="brake")
    assert op.until(lambda: op.ok("get_state")["drives"][1]["brake"] == "fault", 3.0)
    rows = op.ok("get_state")["drives"]
    assert [r["brake"] for i, r in enumerate(rows) if i != 1] == ["closed"] * 5
    op.ok("reset")
    op.advance(0.1)
    assert op.ok("get_state")["drives"][1]["brake"] == "closed"


def test_the_payload_is_none_until_set_load(tmp_path):
    c = VirtualController(clock="lockstep", programs_dir=tmp_path, channel=f"rt-rows-{os.getpid()}-{next(_channels)}")
    try:
        op = Operator(c)
        assert op.ok("get_state")["payload"] is None
        op.ok("set_load", mass=4.0, cx=0.0, cy=12.5, cz=60.0)
        op.advance(0.1)
        assert op.ok("get_state")["payload"] == {"mass": 4.0, "cog": [0.0, 12.5, 60.0]}
        op.ok("set_load", mass=0.0)
        assert op.ok("get_state")["payload"] is None
    finally:
        c.shutdown()
