"""Cycle-time bookkeeping: last and best cycle of a program, and the time per instruction."""

import numpy as np
import pytest

from controller.runtime.kernel.executor import TrajectoryExecutor
from controller.runtime.kernel import cycle_times
from controller.runtime.kernel.cycle_times import CycleTimer, compare

DT = 0.004


def trajectory():
    """Three instructions (lines 2, 3, 4) of 0.4, 0.8 and 0.2 s, sampled every 4 ms."""
    lines = np.repeat([2, 3, 4], [100, 200, 50])
    t = np.arange(len(lines)) * DT
    q = np.outer(np.sin(t), np.ones(6))
    return t, q, lines


def run_cycle(timer, rate=1.0, hold=None, mode="AUTO", program="pick"):
    """One cycle as the runtime would feed it: each period, the line the executor is at."""
    t, q, lines = trajectory()
    ex = TrajectoryExecutor(t, q, lines, initial_rate=rate)
    timer.start(program, mode)
    n = 0
    while not ex.done:
        held = hold is not None and hold[0] <= n < hold[1]
        ex.step(DT, 0.0 if held else rate)
        timer.tick(DT, "pick.prg", ex.line, held=held and ex.stopped)
        n += 1
    timer.tick(DT, "pick.prg", 6)                     # SET DO[1]=ON takes one period
    return timer.finish()


def test_a_cycle_times_each_instruction():
    timer = CycleTimer()
    cycle = run_cycle(timer)
    t, _, lines = trajectory()
    assert cycle.complete and cycle.comparable
    assert cycle.seconds == pytest.approx(t[-1] + DT)
    for line in (2, 3, 4):
        # at full rate the executor is at each line exactly as long as its samples last
        assert cycle.time_of("pick.prg", line) == pytest.approx(DT * np.count_nonzero(lines == line),
                                                             abs=DT * 1.01)
    assert cycle.time_of("pick.prg", 6) == pytest.approx(DT)
    assert [(i.line, i.runs) for i in cycle.instructions] == [(2, 1), (3, 1), (4, 1), (6, 1)]
    assert [i.line for i in cycle.slowest(2)] == [3, 2]
    assert timer.last("PICK") is cycle and timer.best("pick", "AUTO") is cycle


def test_the_best_is_the_shortest_comparable_cycle_per_mode():
    timer = CycleTimer()
    fast = run_cycle(timer)
    slow = run_cycle(timer, rate=0.5)
    assert slow.seconds > fast.seconds
    assert timer.last("pick") is slow and timer.best("pick", "AUTO") is fast
    held = run_cycle(timer, hold=(50, 200))
    assert held.held > 0.2 and not held.comparable
    assert timer.last("pick") is held and timer.best("pick", "AUTO") is fast
    t1 = run_cycle(timer, rate=0.5, mode="T1")
    assert timer.best("pick", "T1") is t1 and timer.best("pick", "AUTO") is fast


def test_a_stopped_cycle_is_the_last_but_never_the_best():
    timer = CycleTimer()
    timer.start("pick", "AUTO")
    timer.tick(DT, "pick.prg", 2)
    stopped = timer.abort()
    assert not stopped.complete and timer.last("pick") is stopped
    assert timer.best("pick", "AUTO") is None and not timer.running
    timer.start("pick", "AUTO")
    timer.tick(DT, "pick.prg", 2)
    timer.start("pick", "AUTO")                    # a new start ends the old cycle unfinished
    assert not timer.last("pick").complete


def test_instructions_in_a_loop_count_their_runs_and_add_up():
    timer = CycleTimer()
    timer.start("loop", "AUTO")
    for _ in range(3):
        for line, periods in ((3, 10), (4, 5)):
            for _ in range(periods):
                timer.tick(DT, "loop.prg", line)
        timer.tick(DT, "loop.prg", 0)              # the ENDLOOP: no instruction of its own
    cycle = timer.finish()
    assert [(i.line, i.runs) for i in cycle.instructions] == [(3, 3), (4, 3)]
    assert cycle.time_of("loop.prg", 3) == pytest.approx(30 * DT)
    assert cycle.seconds == pytest.approx(48 * DT)


def test_compare_says_where_a_cycle_lost_time():
    timer = CycleTimer()
    best = run_cycle(timer)
    timer.start("pick", "AUTO")
    for line, periods in ((2, 100), (3, 300), (4, 50)):
        for _ in range(periods):
            timer.tick(DT, "pick.prg", line)
    worse = timer.finish()
    rows = compare(worse, best)
    assert rows[0][:2] == ("pick.prg", 3) and rows[0][2] - rows[0][3] == pytest.approx(0.4, abs=DT)
    assert rows[-1][:2] == ("pick.prg", 6)         # the SET only the best cycle had


def test_bad_periods_and_names_are_refused_and_ticks_without_a_cycle_ignored():
    timer = CycleTimer()
    timer.tick(DT, "a.prg", 2)
    assert timer.finish() is None and timer.last("a") is None
    timer.start("a", "AUTO")
    for bad in (-0.001, float("nan"), 2.0):
        with pytest.raises(ValueError, match="dt must be a period"):
            timer.tick(bad, "a.prg", 2)
    with pytest.raises(ValueError, match="program must be"):
        timer.start("", "AUTO")
    assert timer.elapsed == 0.0


def test_instructions_beyond_the_limit_fold_into_one_entry(monkeypatch):
    monkeypatch.setattr(cycle_times, "MAX_INSTRUCTIONS", 5)
    timer = CycleTimer()
    timer.start("big", "AUTO")
    for line in range(1, 11):
        timer.tick(DT, "big.prg", line)
    cycle = timer.finish()
    assert len(cycle.instructions) == 6 and cycle.time_of("", 0) == pytest.approx(5 * DT)


def test_an_edited_program_forgets_its_cycles():
    timer = CycleTimer()
    run_cycle(timer)
    timer.forget("PICK")
    assert timer.last("pick") is None and timer.best("pick", "AUTO") is None
