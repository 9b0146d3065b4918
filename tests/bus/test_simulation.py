"""The master knows a bus, a clock and a BusSimulation, never the emulated drives behind it."""

from __future__ import annotations

import ast
import time
from pathlib import Path

import numpy as np

from controller.bus import CanopenMaster
from controller.drives import emulate_drives
from controller.fieldbus.simulation import BusSimulation

CONTROLLER = Path(__file__).parents[2] / "controller"
#: package -> the controller packages it must never import (the master and the emulated drives
#: meet only in controller.cell; what both need is in controller.fieldbus, below both)
FORBIDDEN = {"bus": {"drives", "cell"}, "drives": {"bus", "cell"}, "fieldbus": {"bus", "drives", "cell"},
             "canbridge": {"bus", "drives", "cell"}}


def _controller_imports(package: str) -> dict[str, set[str]]:
    """Per module of ``controller/<package>``, the controller packages it imports (anywhere in it)."""
    found = {}
    for path in sorted((CONTROLLER / package).glob("*.py")):
        names = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.add(node.module)
            elif isinstance(node, ast.Import):
                names.update(alias.name for alias in node.names)
        found[path.name] = {n.split(".")[1] for n in names if n.startswith("controller.") and n.count(".") >= 1}
    return found


def test_the_master_side_imports_nothing_of_the_emulator():
    for package, forbidden in FORBIDDEN.items():
        for module, packages in _controller_imports(package).items():
            assert not packages & forbidden, f"controller/{package}/{module} imports {sorted(packages & forbidden)}"


def test_a_master_not_handed_the_simulation_treats_the_drives_as_real(robot, channel):
    """No registry joins the two: without ``simulation=`` the master never steps the drives,
    which answer from their own thread, as drives on a real bus do."""
    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, channel=channel, clock="realtime", sync_timeout_periods=100,
                           heartbeat_timeout=2.0) as master:
            master.boot()
            master.configure()
            fb = master.enable(timeout=5.0)  # the drives' own thread, on a busy machine: slower
            answered = 0                     # cycles whose TPDOs came within the wait (on a busy
            for _ in range(20):              # machine the drives' own thread may miss a few)
                fb = master.cycle(None)
                answered += bool(fb.fresh.any())
            assert fb.enabled and answered >= 10
            assert not drives.simulation.stepping
            assert master.plant_cpu_seconds == 0.0
            assert master.simulation is not drives.simulation


def test_the_handed_simulation_is_stepped_and_shares_one_fault_injector(robot, channel):
    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, channel=channel, simulation=drives.simulation) as master:
            master.start()
            assert drives.simulation.stepping
            assert master.faults is drives.faults
            q0 = master.feedback.position.copy()
            for k in range(1, 26):
                fb = master.cycle(q0 + 1e-3 * k)
            assert np.all(fb.fresh)
            assert master.plant_cpu_seconds > 0.0
        assert not drives.simulation.stepping      # the drives have their own thread back


def test_a_simulation_without_nodes_settles_at_once():
    sim = BusSimulation()
    assert not sim.has_nodes and sim.settled()
    assert sim.settle(lambda: 0, timeout=0.01)


def test_co_simulated_drives_watch_a_realtime_master_that_stalls(robot, channel):
    """Stepped in the master's thread, the drives still keep their heartbeats and SYNC watchdog
    on their own when that thread stops cycling: heartbeats go on, and once the SYNC-loss window
    has passed every enabled axis faults with 0x8700, as a real drive does."""
    import can

    from controller.fieldbus import cia402 as sm

    with emulate_drives(robot, channel=channel) as drives:
        with CanopenMaster(robot, channel=channel, simulation=drives.simulation, clock="realtime",
                           sync_timeout_periods=10, heartbeat_period=0.05) as master:
            master.start()
            for _ in range(10):
                master.cycle(None)
            assert all(node.state == sm.OPERATION_ENABLED for node in drives.nodes)
            with can.Bus(interface="virtual", channel=channel) as listener:
                stalled = time.monotonic()                  # the master's thread stops here
                heartbeats = []
                while time.monotonic() - stalled < 0.5:
                    msg = listener.recv(0.05)
                    if msg is not None and msg.arbitration_id == 0x701:
                        heartbeats.append(time.monotonic() - stalled)
            assert len(heartbeats) >= 5                        # 50 ms heartbeats through the stall
            # the window is 10.5 periods (42 ms): well within the half second
            assert all(node.state in (sm.FAULT, sm.FAULT_REACTION_ACTIVE) for node in drives.nodes)
            assert all(node.error_code == 0x8700 for node in drives.nodes)
