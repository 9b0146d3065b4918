"""The realtime kernel publishes its state slowly while no session is connected, at full rate
for a session from the moment it connects."""

from __future__ import annotations

import os
import time

from controller.runtime import VirtualController
from controller.runtime.kernel.observation import STATE_RATE, UNWATCHED_STATE_RATE


def _state_times(cabinet, seconds: float) -> set[float]:
    """The distinct controller times of the state the service side holds, sampled for ``seconds``."""
    seen = set()
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        seen.add(cabinet.snapshot()["time"])
        time.sleep(0.01)
    return seen


def test_the_state_comes_slowly_while_nobody_listens_and_at_full_rate_to_a_session(tmp_path):
    assert UNWATCHED_STATE_RATE < STATE_RATE / 10
    with VirtualController("sr4c", programs_dir=tmp_path, clock="realtime",
                           channel=f"rt-rate-{os.getpid()}") as cabinet:
        time.sleep(0.3)
        assert len(_state_times(cabinet, 1.0)) <= 3            # about one a second (20 at full rate)
        with cabinet.connect() as session:
            first = session.command("get_state").data["time"]
            assert session.command("take_control").ok              # control: statistics of the kernel itself
            now = session.command("get_statistics").data["time"]
            assert now - first < 0.2                                # the first snapshot is fresh
            states = []
            end = time.monotonic() + 1.0
            while time.monotonic() < end:
                event = session.events().get(timeout=1.0)
                if event.kind == "state":
                    states.append(event.data["time"])
            assert len(states) >= STATE_RATE / 2                # a session sees the cell move on
            assert states[-1] > first
        time.sleep(0.2)
        assert len(_state_times(cabinet, 1.0)) <= 3            # the last one gone: slow again
