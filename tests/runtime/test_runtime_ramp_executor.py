"""The jerk-limited ramp and time-scaled trajectory execution (hold, continue, override)."""

import numpy as np
import pytest

from controller.runtime.kernel.executor import TrajectoryExecutor, rate_limits
from controller.runtime.kernel.ramp import Ramp

DT = 0.004


@pytest.mark.parametrize("start,target", [(1.0, 0.0), (0.0, 1.0), (0.3, 0.9), (1.0, 0.5)])
def test_ramp_reaches_target_without_overshoot_within_bounds(start, target):
    r = Ramp(4.0, 40.0, start)
    xs, vs = [start], [0.0]
    for _ in range(400):
        xs.append(r.step(target, DT))
        vs.append(r.xd)
    xs, vs = np.array(xs), np.array(vs)
    assert xs[-1] == target and vs[-1] == 0.0
    lo, hi = min(start, target), max(start, target)
    assert xs.min() >= lo - 1e-12 and xs.max() <= hi + 1e-12
    assert np.abs(vs).max() <= 4.0 + 1e-9
    assert np.abs(np.diff(vs)).max() / DT <= 40.0 + 1e-6


def test_ramp_stop_time_bounds_the_actual_stop():
    r = Ramp(20.0, 400.0, 0.0)
    for _ in range(30):
        r.step(1.0, DT)
    bound = r.stop_time()
    n = 0
    while not (r.x == 0.0 and r.xd == 0.0):
        r.step(0.0, DT)
        n += 1
    assert n * DT <= bound + DT


def line_trajectory(n=501):
    """A smooth rest-to-rest joint motion (quintic) sampled every 4 ms."""
    t = np.arange(n) * DT
    s = t / t[-1]
    h = 10 * s**3 - 15 * s**4 + 6 * s**5
    q = np.outer(h, np.radians([30, -20, 10, 40, 25, 60]))
    return t, q


def run(ex, rates):
    out = []
    for r in rates:
        out.append(ex.step(DT, r))
    return np.array(out)


def test_full_rate_reproduces_the_samples_exactly():
    t, q = line_trajectory()
    ex = TrajectoryExecutor(t, q, initial_rate=1.0)
    out = run(ex, [1.0] * (len(t) - 1))
    np.testing.assert_allclose(out, q[1:], atol=1e-12)
    assert ex.done


def distance_to_path(points, path):
    """Distance of each point to the polyline ``path`` (joint space)."""
    a, b = path[:-1], path[1:]
    ab = b - a
    out = []
    for p in points:
        h = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-30), 0, 1)
        out.append(np.min(np.linalg.norm(a + h[:, None] * ab - p, axis=1)))
    return np.array(out)


def test_hold_stops_on_the_path_and_continue_resumes_the_same_path():
    t, q = line_trajectory()
    qd = np.gradient(q, DT, axis=0)
    a_lim, j_lim = np.full(6, 10.0), np.full(6, 100.0)
    ex = TrajectoryExecutor(t, q, None, *rate_limits(qd, a_lim, j_lim), initial_rate=1.0)
    held = run(ex, [1.0] * 150 + [0.0] * 150)
    assert ex.stopped and not ex.done
    v = np.diff(held, axis=0) / DT
    assert np.all(v[-20:] == 0.0)                       # at rest
    acc = np.diff(v, axis=0) / DT
    planned = np.abs(np.diff(q, 2, axis=0) / DT**2).max(axis=0)
    assert np.all(np.abs(acc).max(axis=0) <= planned + 0.5 * a_lim + 1e-6)   # the hold adds at most half
    rest = run(ex, [1.0] * 1000)
    assert ex.done
    everything = np.concatenate([held, rest])
    assert distance_to_path(everything, q).max() < 1e-9
    np.testing.assert_allclose(everything[-1], q[-1])
    assert np.all(np.diff(np.linalg.norm(everything - q[0], axis=1)) >= -1e-12)   # never backwards


def test_override_changes_speed_smoothly_on_the_same_path():
    t, q = line_trajectory()
    ex = TrajectoryExecutor(t, q, initial_rate=1.0)
    out = run(ex, [1.0] * 100 + [0.3] * 2000)
    assert ex.done
    v = np.diff(out, axis=0) / DT
    speed = np.linalg.norm(v, axis=1)
    assert distance_to_path(out, q).max() < 1e-9
    jumps = np.abs(np.diff(speed))
    assert jumps.max() < 0.02                           # rad/s per period: no step in speed
    assert (len(out) - 100) * DT > 0.9 * (t[-1] - 100 * DT) / 0.3 * 0.9


def test_cap_limits_the_rate():
    t, q = line_trajectory()
    ex = TrajectoryExecutor(t, q, cap=0.5, initial_rate=1.0)
    assert ex.rate == 0.5
    run(ex, [1.0] * 10)
    assert ex.rate == 0.5 and abs(ex.tau - 10 * DT * 0.5) < 1e-12


def test_bad_shapes_are_refused_with_the_shapes():
    with pytest.raises(ValueError, match=r"\(3,\).*\(3, 5\)"):
        TrajectoryExecutor(np.zeros(3), np.zeros((3, 5)))


def test_a_called_programs_line_with_the_callers_number_is_an_instruction_of_its_own():
    """Line 3 of the caller, then line 3 of the CALLed file in the same planned step: stepping
    stops between them (the file changes although the line number does not)."""
    t = np.arange(9) * 0.1
    q = np.zeros((9, 6))
    lines = np.array([3, 3, 3, 3, 3, 3, 4, 4, 4])
    files = np.array([0, 0, 0, 1, 1, 1, 1, 1, 1])
    by_line = TrajectoryExecutor(t, q, lines)
    by_file = TrajectoryExecutor(t, q, lines, file_index=files)
    assert list(by_line.boundaries()) == pytest.approx([0.0, 0.6, 0.8])
    assert list(by_file.boundaries()) == pytest.approx([0.0, 0.3, 0.6, 0.8])
    assert by_file.next_boundary(0.1) == pytest.approx(0.3)
    assert by_file.previous_boundary(0.5) == pytest.approx(0.3)
    with pytest.raises(ValueError, match=r"\(9,\).*\(4,\)"):
        TrajectoryExecutor(t, q, lines, file_index=files[:4])
