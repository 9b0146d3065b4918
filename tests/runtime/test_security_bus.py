"""Attacks from a third node on the cell's bus (issue 25), driven as an attacker would: a
``canopen.Network`` on the same virtual channel as a lockstep cabinet."""

from __future__ import annotations

import canopen
import numpy as np
import pytest

from controller.fieldbus import EDS_PATH
from controller.runtime.kernel.states import State

from runtime_helpers import Operator


@pytest.fixture
def third_node(cabinet):
    network = canopen.Network()
    network.connect(interface="virtual", channel=cabinet.channel)
    yield network
    network.disconnect()


def codes(op) -> set:
    return {(a["code"], a["axis"]) for a in op.ok("get_state")["alarms"]}


def test_harmless_frames_of_a_third_node_on_an_unused_id_break_nothing(op, cabinet, third_node):
    """1 kHz frames on 0x123 gave 0x8700 on all six axes after 0.42 s: the lockstep counters took
    a foreign frame as one of the drives'."""
    op.ready("T2")
    q0 = cabinet.feedback.position.copy()
    for _ in range(250):                                   # 1 s at 4 ms, four frames a cycle
        for k in range(4):
            third_node.send_message(0x123, bytes([k]) * 8)
        op.advance(cabinet.period)
    assert codes(op) == set() and op.state() == State.IDLE
    assert cabinet.feedback.fresh.all()
    assert np.abs(cabinet.feedback.position - q0).max() < 1e-3
