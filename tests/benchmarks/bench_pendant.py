"""Share of late controller cycles with and without the pendant attached.

The cabinet runs as the pendant runs it by default: ``controller serve`` in its own process
(realtime clock, 4 ms). Three phases of ``--seconds`` each, measured in the same run:

1. ``bare``: only a silent observer session (the peer to compare against);
2. ``pendant``: the real pendant app (headless, over the socket) holding the enabling switch,
   jogging continuously and cycling through its busiest screens (views plots at 10 Hz, the
   drives screen with the CAN frame monitor on);
3. ``in_process``: the same pendant work with the controller inside the pendant's process,
   the arrangement the subprocess default avoids (GIL shared with the UI).

Prints one JSON object: per phase the cycles, late cycles, their share and the jitter p99 the
controller reports, and whether the pendant phase stays within the realtime target.

    .venv/bin/python tests/benchmarks/bench_pendant.py --seconds 10
"""

from __future__ import annotations

import argparse
import asyncio
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from pendant.app import PendantApp  # noqa: E402
from pendant.connection import Connection  # noqa: E402
from pendant.processes import Cabinet, attach, in_process  # noqa: E402

LATE_SHARE_TARGET = 0.01  # realtime target: at most 1 % of cycles late


def bus_counters(connection: Connection) -> dict:
    state = connection.command("get_state")
    if not state.ok:
        raise SystemExit(f"get_state failed: {state.error}")
    bus = state.data.get("bus", {})
    return {"cycles": int(bus.get("cycles", 0)), "late": int(bus.get("late_cycles", 0)), "jitter_p99_ms": float(bus.get("jitter_p99_ms", 0.0))}


def phase_result(before: dict, after: dict, seconds: float) -> dict:
    cycles = after["cycles"] - before["cycles"]
    late = after["late"] - before["late"]
    return {"seconds": seconds, "cycles": cycles, "late_cycles": late, "late_share": late / cycles if cycles else None, "jitter_p99_ms": after["jitter_p99_ms"]}


async def drive_pendant(connection: Connection, seconds: float) -> dict:
    """Run the real app headless and work it like an operator for ``seconds``."""
    app = PendantApp(connection)
    presses = 0
    async with app.run_test(size=(120, 36)) as pilot:
        deadline = time.monotonic() + 20
        while not (app.in_control and app.snapshot.connected) and time.monotonic() < deadline:
            await pilot.pause(0.05)
        await pilot.press("f10")
        await pilot.press("f9")
        before = bus_counters(connection)
        start = time.monotonic()
        screens = ("jog", "views", "drives", "views", "program", "jog")
        while time.monotonic() - start < seconds:
            i = int((time.monotonic() - start) / 1.5)
            mode = screens[i % len(screens)]
            if app.current_mode != mode:
                await app.switch_mode(mode)
            if mode == "jog":
                for _ in range(5):  # a held key repeating at 25 Hz
                    await pilot.press("q" if (i // len(screens)) % 2 == 0 else "a")
                    presses += 1
                    await pilot.pause(0.04)
            else:
                await pilot.pause(0.1)
        after = bus_counters(connection)
        await pilot.press("f9")
    return {**phase_result(before, after, seconds), "key_presses": presses}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    programs = Path(tempfile.mkdtemp(prefix="bench-pendant-")) / "programs"
    shutil.copytree(REPO / "programs", programs)

    cabinet = Cabinet(programs=str(programs))
    cabinet.wait_ready()
    try:
        observer = attach(cabinet.host, cabinet.port)
        time.sleep(1.0)  # let the cabinet settle after boot before counting
        before = bus_counters(observer)
        time.sleep(args.seconds)  # the bare phase: nothing but the cabinet itself
        bare = phase_result(before, bus_counters(observer), args.seconds)
        observer.close()
        pendant = asyncio.run(drive_pendant(attach(cabinet.host, cabinet.port), args.seconds))
    finally:
        cabinet.shutdown()

    connection = in_process(programs=str(programs))
    try:
        embedded = asyncio.run(drive_pendant(connection, args.seconds))
    finally:
        connection.close()

    share = pendant["late_share"] or 0.0
    print(json.dumps({
        "benchmark": "pendant_late_cycles",
        "period_ms": 4.0,
        "target_late_share": LATE_SHARE_TARGET,
        "bare": bare,
        "pendant": pendant,
        "in_process": embedded,
        "pendant_within_target": share <= LATE_SHARE_TARGET,
        "peer": "bare (same cabinet process, no pendant attached)",
    }))


if __name__ == "__main__":
    main()
