"""The CiA 402 state machine: statusword patterns and controlword transitions."""

import pytest

from controller.fieldbus import cia402 as sm


@pytest.mark.parametrize("statusword, state", [
    (0x0000, sm.NOT_READY_TO_SWITCH_ON), (0x0250, sm.SWITCH_ON_DISABLED),
    (0x0231, sm.READY_TO_SWITCH_ON), (0x0233, sm.SWITCHED_ON), (0x1237, sm.OPERATION_ENABLED),
    (0x0217, sm.QUICK_STOP_ACTIVE), (0x021F, sm.FAULT_REACTION_ACTIVE), (0x0218, sm.FAULT),
    (0x2238, sm.FAULT),
])
def test_statusword_patterns_decode_to_their_state(statusword, state):
    assert sm.decode_state(statusword) == state


@pytest.mark.parametrize("state", sm.STATES)
def test_state_bits_decode_back(state):
    assert sm.decode_state(sm.state_bits(state) | sm.SW_REMOTE) == state


def test_enable_sequence_walks_transitions_2_3_4():
    state, cw, seen = sm.SWITCH_ON_DISABLED, 0, []
    for _ in range(5):
        new_cw = sm.controlword_towards(state, sm.OPERATION_ENABLED)
        state, transition = sm.next_state(state, new_cw, cw)
        cw = new_cw
        if transition:
            seen.append(transition)
    assert state == sm.OPERATION_ENABLED
    assert seen == [2, 3, 4]


def test_fault_reset_needs_the_rising_edge_of_bit_7():
    assert sm.next_state(sm.FAULT, 0x80, 0x80) == (sm.FAULT, None)
    assert sm.next_state(sm.FAULT, 0x80, 0x00) == (sm.SWITCH_ON_DISABLED, 15)
    assert sm.next_state(sm.FAULT, 0x0F, 0x00) == (sm.FAULT, None)


def test_quick_stop_from_operation_enabled_and_its_exit():
    assert sm.next_state(sm.OPERATION_ENABLED, sm.CW_QUICK_STOP, 0x0F) == (sm.QUICK_STOP_ACTIVE, 11)
    assert sm.next_state(sm.QUICK_STOP_ACTIVE, sm.CW_DISABLE_VOLTAGE, 0x02) == (sm.SWITCH_ON_DISABLED, 12)
    # option code 2 ends the quick stop by itself; enable operation does not resume it
    assert sm.next_state(sm.QUICK_STOP_ACTIVE, 0x0F, 0x02, quick_stop_option=2)[0] == sm.QUICK_STOP_ACTIVE
    assert sm.next_state(sm.QUICK_STOP_ACTIVE, 0x0F, 0x02, quick_stop_option=6) == (sm.OPERATION_ENABLED, 16)


def test_disable_commands_from_operation_enabled():
    assert sm.next_state(sm.OPERATION_ENABLED, 0x07, 0x0F) == (sm.SWITCHED_ON, 5)
    assert sm.next_state(sm.OPERATION_ENABLED, 0x06, 0x0F) == (sm.READY_TO_SWITCH_ON, 8)
    assert sm.next_state(sm.OPERATION_ENABLED, 0x00, 0x0F) == (sm.SWITCH_ON_DISABLED, 9)


def test_steering_towards_an_unknown_state_says_what_is_allowed():
    with pytest.raises(ValueError, match="OPERATION ENABLED"):
        sm.controlword_towards(sm.SWITCHED_ON, "FLYING")
