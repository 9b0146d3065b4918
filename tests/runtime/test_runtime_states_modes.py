"""The cabinet's state machine, mode rules, enabling switch, I/O and alarm list (no bus)."""

import itertools

import pytest

from controller.errors import CommandError, ModeError, TransitionError
from controller.runtime.kernel.alarm_list import FOLLOWING_ERROR, AlarmList
from controller.runtime.kernel.digital_io import VirtualIO
from controller.runtime.kernel.operating_modes import EnablingState, EnablingSwitch, Mode, ModeRules, check_motion_allowed
from controller.runtime.kernel.states import TRANSITIONS, State, StateMachine

ORDINARY = {
    (State.BOOTING, State.SERVO_OFF),
    (State.SERVO_OFF, State.IDLE), (State.SERVO_OFF, State.HELD),
    (State.IDLE, State.SERVO_OFF), (State.IDLE, State.JOGGING), (State.IDLE, State.RUNNING),
    (State.JOGGING, State.IDLE), (State.JOGGING, State.HELD),
    (State.RUNNING, State.HELD), (State.RUNNING, State.IDLE),
    (State.HELD, State.RUNNING), (State.HELD, State.IDLE), (State.HELD, State.SERVO_OFF),
    (State.HELD, State.JOGGING),
    (State.FAULT, State.SERVO_OFF), (State.ESTOP, State.SERVO_OFF),
}


def machine_in(state: State) -> StateMachine:
    m = StateMachine(lambda: 0.0)
    m._state = state
    return m


@pytest.mark.parametrize("source,target", list(itertools.product(State, State)))
def test_every_pair_of_states_is_allowed_or_refused_as_designed(source, target):
    m = machine_in(source)
    if target in (State.FAULT, State.ESTOP):
        expected = source != target and not (source == State.ESTOP and target == State.FAULT)
    else:
        expected = (source, target) in ORDINARY
    assert m.can(target) is expected
    if expected:
        tr = m.go(target, "test")
        assert (tr.source, tr.target) == (source, target)
        assert m.state == target
    else:
        with pytest.raises(TransitionError) as err:
            m.go(target, "test")
        assert str(source) in str(err.value) and str(target) in str(err.value)
        assert m.state == source


def test_transition_table_matches_the_documented_set():
    table = {(s, t) for s, targets in TRANSITIONS.items() for t in targets}
    assert table == ORDINARY


def test_every_transition_is_logged_with_time_and_reason():
    clock = iter([1.0, 2.0, 3.0])
    seen = []
    m = StateMachine(lambda: next(clock), on_transition=seen.append)
    m.go(State.SERVO_OFF, "booted")
    m.go(State.IDLE, "servo on")
    m.go(State.ESTOP, "E-stop pressed")
    assert [(t.time, t.source, t.target, t.reason) for t in m.log] == [
        (1.0, State.BOOTING, State.SERVO_OFF, "booted"),
        (2.0, State.SERVO_OFF, State.IDLE, "servo on"),
        (3.0, State.IDLE, State.ESTOP, "E-stop pressed"),
    ]
    assert seen == m.log
    assert m.log[-1].text() == "idle -> estop: E-stop pressed"


def test_refusal_says_what_to_do():
    m = machine_in(State.ESTOP)
    with pytest.raises(TransitionError, match="release the E-stop, then reset"):
        m.require(State.IDLE, action="run")


@pytest.mark.parametrize("mode,enabling,jog,ok", [
    (Mode.T1, EnablingState.ENABLED, True, True),
    (Mode.T1, EnablingState.RELEASED, True, False),
    (Mode.T1, EnablingState.PANIC, False, False),
    (Mode.T2, EnablingState.ENABLED, False, True),
    (Mode.T2, EnablingState.PANIC, True, False),
    (Mode.AUTO, EnablingState.RELEASED, False, True),
    (Mode.AUTO, EnablingState.ENABLED, True, False),   # no jogging in AUTO
])
def test_mode_rules(mode, enabling, jog, ok):
    if ok:
        check_motion_allowed(mode, enabling, jog=jog)
    else:
        with pytest.raises(ModeError):
            check_motion_allowed(mode, enabling, jog=jog)


def test_only_t1_reduces_speed():
    assert [ModeRules.of(m).reduced_speed for m in Mode] == [True, False, False]


def test_enabling_watchdog_releases_without_refresh():
    sw = EnablingSwitch(watchdog=0.25)
    sw.set(EnablingState.ENABLED, now=0.0)
    assert not sw.poll(0.2) and sw.enabled
    sw.set(EnablingState.ENABLED, now=0.2)   # refresh
    assert not sw.poll(0.44) and sw.enabled
    assert sw.poll(0.46) and sw.state == EnablingState.RELEASED
    assert not sw.poll(1.0)                  # released once
    sw.set(EnablingState.PANIC, now=1.0)
    assert not sw.enabled and not sw.poll(5.0) and sw.state == EnablingState.PANIC


def test_virtual_io_is_one_based_and_checked():
    io = VirtualIO()
    io.set_input(16, True)
    io.set_output(1, True)
    assert io.inputs[15] and io.outputs[0] and io.input(16) and io.output(1)
    for bad in (0, 17, True):
        with pytest.raises(CommandError, match="index from 1 to 16"):
            io.set_input(bad, True)
    assert sum(io.inputs) == 1


def test_alarm_list_dedupes_acknowledges_and_logs(tmp_path):
    log = tmp_path / "logs" / "alarms.log"
    raised = []
    al = AlarmList(log, on_alarm=raised.append)
    a = al.raise_alarm(FOLLOWING_ERROR, "following error too large", 1.5, axis=3)
    assert al.raise_alarm(FOLLOWING_ERROR, "again", 1.6, axis=3) is None   # still active
    b = al.raise_alarm(FOLLOWING_ERROR, "following error too large", 1.7, axis=4)
    assert [x.id for x in raised] == [a.id, b.id]
    assert al.snapshot()[0] == {"id": a.id, "code": "0x8611", "text": "following error too large",
                                "time": 1.5, "axis": 3, "severity": "fault", "active": True,
                                "acknowledged": False}
    al.acknowledge(a.id, 2.0)
    assert al.all()[0].acknowledged and al.all()[0].active
    al.reset(3.0)
    assert al.active() == []
    al.close()
    lines = log.read_text().splitlines()
    assert lines[0].startswith("1.500 RAISE id=") and "code=0x8611 axis=3" in lines[0]
    assert sum("CLEAR" in ln for ln in lines) == 2 and any(" ACK " in ln for ln in lines)
