"""The holding brake on the bus: statusword bit 14 (manufacturer-specific) follows each drive's
brake, in the TPDO the master already receives (no extra frame, no extra byte)."""

import numpy as np

from controller.bus import CanopenMaster
from controller.drives import emulate_drives
from controller.fieldbus.cia402 import SW_BRAKE_OPEN
from controller.bus.config import TPDO_BYTES
from controller.drives.plant import BRAKE_RELEASE_TIME

PERIOD = 0.004
Q = np.radians([0, -50, 70, 20, 40, 0])


def released(drives) -> tuple[bool, ...]:
    """What the plant's brakes really are (not what the drives say)."""
    return tuple(not closed for closed in drives.brakes_closed)


def test_bit_14_follows_the_dynamics_plants_brakes_through_enable_release_and_disable(robot, channel):
    with emulate_drives(robot, channel=channel, plant="dynamics", start_position=Q) as drives:
        with CanopenMaster(robot, channel=channel, simulation=drives.simulation) as master:  # lockstep
            master.boot()
            master.configure()
            fb = master.cycle(None)
            assert fb.brake_open == (False,) * 6 == released(drives)     # servo off: closed
            fb = master.enable()
            assert fb.enabled
            assert fb.brake_open == (False,) * 6 == released(drives)     # enabled, still releasing
            seen_while_enabled = []
            for _ in range(round(2 * BRAKE_RELEASE_TIME / PERIOD)):
                fb = master.cycle(Q)
                assert fb.brake_open == released(drives)                 # every cycle, every axis
                seen_while_enabled.append(fb.brake_open[0])
            assert fb.brake_open == (True,) * 6
            # closed for about the release time after the enable, then open
            opened_at = seen_while_enabled.index(True)
            assert abs(opened_at * PERIOD - BRAKE_RELEASE_TIME) <= 3 * PERIOD, opened_at
            assert all(fb.statusword[i] & SW_BRAKE_OPEN for i in range(6))
            with master.sdo(3) as sdo:                                   # the same bit over SDO
                assert sdo[0x6041].raw & SW_BRAKE_OPEN
            fb = master.disable()
            fb = master.cycle(None)
            assert fb.brake_open == (False,) * 6 == released(drives)
            assert fb.state[0] == "SWITCH ON DISABLED"
            assert TPDO_BYTES == (6, 8)                                  # the bit costs no byte


def test_a_failed_brake_reads_closed_while_the_arm_sags_and_the_drive_faults(robot, channel):
    """A failed brake is engaged but does not hold: the bit says what the drive commands (closed)
    and the drive reports the slip with EMCY 0xFF10."""
    with emulate_drives(robot, channel=channel, plant="dynamics", start_position=Q) as drives:
        with CanopenMaster(robot, channel=channel) as master:
            master.boot()
            master.configure()
            drives.faults.inject(2, "brake")
            for _ in range(100):
                fb = master.cycle(None)
            assert fb.state[1].startswith("FAULT")
            assert not fb.brake_open[1]
            with master.sdo(2) as sdo:
                assert sdo[0x603F].raw == 0xFF10


def test_the_inertia_plant_reports_its_brake_output_open_exactly_while_powered(robot, channel):
    """It models no brake: the drive's brake output is released while its power stage is on."""
    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, channel=channel) as master:
            master.boot()
            master.configure()
            fb = master.cycle(None)
            assert fb.brake_open == (False,) * 6
            master.enable(axes=[1, 3])
            fb = master.cycle(None)
            assert fb.brake_open == (True, False, True, False, False, False) == released(drives)
            master.disable(axes=[1])
            fb = master.cycle(None)
            assert fb.brake_open == (False, False, True, False, False, False) == released(drives)
