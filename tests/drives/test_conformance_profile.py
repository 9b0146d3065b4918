"""Profile position by the book: the drive's own profile ends a move on its target, within the
position window 0x6067 and never beyond it, whatever the speed and distance.

A foreign master (canopen's public API for the set-up, raw frames on simulated bus time for
the moves: the ``stepped`` fixture's :class:`tests.drives.conformance.SteppedSync`) against node 1 of the emulated drives
in lockstep, so that moves of a second cost a fraction of one.
"""

from __future__ import annotations

import math

import pytest

from controller.drives import emulate_drives
from controller.fieldbus import EDS_PATH
from tests.drives.conformance import enable, foreign_master, increments_per_rad

TARGET_REACHED = 1 << 10
#: (distance [deg], profile velocity [deg/s]): short and long, slow and fast, both ways
MOVES = ((2.0, 40.0), (12.0, 40.0), (-12.0, 100.0), (45.0, 150.0), (-90.0, 150.0), (5.0, 10.0))
SETTLE = 25           # periods watched after target reached (the loop's overshoot comes late)


@pytest.mark.parametrize("plant", ("inertia", "dynamics"))
def test_a_profile_move_never_passes_its_target_by_more_than_the_window(robot, channel, plant, stepped):
    with emulate_drives(robot, channel=channel, plant=plant) as drives:
        drives.simulation.lockstep = True          # the drives' time: the frames' stamps
        with foreign_master(channel, str(EDS_PATH), "stopped") as (network, node):
            ipr = increments_per_rad(node)
            window = node.sdo[0x6067].raw
            enable(node, 1)
            _, position = stepped.cycle(0x0F, node.sdo[0x6064].raw)
            for degrees, speed in MOVES:
                node.sdo[0x6081].raw = round(math.radians(speed) * ipr)
                target = position + round(math.radians(degrees) * ipr)
                sense = 1 if degrees > 0 else -1
                stepped.cycle(0x1F, target)               # new set-point
                beyond, reached, periods = 0, 0, 0
                ideal = abs(math.radians(degrees)) / math.radians(speed) + 0.2   # (+ ramps)
                while reached < SETTLE and periods < 2 * ideal / stepped.period:
                    status, position = stepped.cycle(0x0F, target)
                    beyond = max(beyond, (position - target) * sense)
                    reached = reached + 1 if status & TARGET_REACHED else 0
                    periods += 1
                move = f"{degrees:+g} deg at {speed:g} deg/s"
                assert reached == SETTLE, f"{move}: target not reached in {periods} periods"
                assert beyond <= window, f"{move}: {math.degrees(beyond / ipr):.4f} deg past the target"
                assert abs(position - target) <= window, move
