"""A third party's master for the emulated drives, built on canopen's public API only.

What someone testing their own master would write: a ``canopen.Network`` on the drives'
channel, a ``canopen.BaseNode402`` per drive, PDOs mapped through ``node.tpdo`` and a SYNC
producer (``network.sync.start``). Nothing here imports from ``controller``.
"""

from __future__ import annotations

import contextlib
import time

import canopen

SYNC_PERIOD = 0.01   # [s]; the drives' interpolation period 0x60C2 is set to match


@contextlib.contextmanager
def user_network(channel: str, eds: str, node_ids=(1,), sync: bool = True, configure: bool = True,
                 rpdos=None, bus=None):
    """A canopen Network with BaseNode402 nodes, TPDO1 = statusword + position actual,
    TPDO2 = velocity + torque actual, TPDO3 = mode display + digital inputs (every SYNC);
    ``configure=False`` leaves the drives' configuration as it is (PDOs, period, watchdog);
    ``rpdos`` ``{number: (index, ...)}`` maps RPDOs (on SYNC), sent by canopen every SYNC period;
    ``bus`` the python-can keywords of another bus (default: the virtual ``channel``)."""
    network = canopen.Network()
    network.NOTIFIER_CYCLE = 0.05
    network.connect(**(bus or {"interface": "virtual", "channel": channel}))
    nodes = {}
    try:
        for node_id in node_ids:
            node = canopen.BaseNode402(node_id, eds)
            # patient time-outs: the machine running the tests may be busy (2 cores, many jobs)
            node.sdo.RESPONSE_TIMEOUT = 2.0
            node.TIMEOUT_SWITCH_OP_MODE = node.TIMEOUT_SWITCH_STATE_SINGLE = 2.0
            node.TIMEOUT_SWITCH_STATE_FINAL = 4.0
            node.TIMEOUT_CHECK_TPDO = node.TIMEOUT_RESET_FAULT = 1.0
            network.add_node(node)
            node.nmt.state = "PRE-OPERATIONAL"
            nodes[node_id] = node
            if not configure:
                continue
            node.sdo[0x60C2][1].raw = round(SYNC_PERIOD * 1000)
            node.sdo[0x60C2][2].raw = -3
            node.sdo[0x2010].raw = 0          # no SYNC/RPDO loss watchdog: the SYNC is wall-clock here
            node.tpdo.read()
            layouts = {1: (0x6041, 0x6064), 2: (0x606C, 0x6077), 3: (0x6061, 0x60FD)}
            for number, objects in layouts.items():
                pdo = node.tpdo[number]
                pdo.clear()
                for obj in objects:
                    pdo.add_variable(obj)
                pdo.trans_type = 1
                pdo.enabled = True
            node.tpdo.save()
            node.rpdo.read()
            for number in (1, 2, 3, 4):
                pdo = node.rpdo[number]
                pdo.clear()
                for obj in (rpdos or {}).get(number, ()):
                    pdo.add_variable(obj)
                pdo.trans_type = 1
                pdo.enabled = number in (rpdos or {})
            node.rpdo.save()
            node.setup_402_state_machine(read_pdos=False)
            nodes[node_id] = node
        network.nmt.state = "OPERATIONAL"
        if sync:
            network.sync.start(SYNC_PERIOD)
        for node in nodes.values():
            for number in (rpdos or {}):
                node.rpdo[number].start(SYNC_PERIOD)
        yield network, nodes
    finally:
        for node in nodes.values():
            for number in (rpdos or {}):
                node.rpdo[number].stop()
        network.sync.stop()
        network.disconnect()


def wait_until(node, condition, timeout: float = 10.0) -> bool:
    """Check ``condition()`` after each statusword TPDO until it holds (True) or ``timeout``."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            node.check_statusword(timeout=0.5)
        except RuntimeError:
            continue
        if condition():
            return True
    return False


def value(node, index: int) -> int:
    """The latest TPDO value of object ``index``."""
    return node.tpdo_values[index]
