"""Share of late controller cycles with and without the pendant attached.

The cabinet runs as the pendant runs it by default: ``controller serve`` in its own process
(realtime clock, 4 ms). Phases of ``--seconds`` each, on the same cabinet, twice in turn:

1. ``bare``: only a silent observer session (the peer);
2. ``script``: the pendant's commands from a bare API client, no UI (servo on, the enabling
   switch refreshed every 80 ms, continuous J1 jogs refreshed at 25 Hz);
3. ``pendant``: the real app (headless, over the socket) doing the same while it shows the jog,
   views (plots at 10 Hz), program and run screens in turn;
4. ``pendant_monitor``: the same with the drives screen's CAN frame monitor on (the cabinet then
   streams every frame to the pendant).

Prints one JSON object: per phase the share of late cycles (all runs pooled and per run) and the
jitter p99 the controller reports, and whether the pendant stays within the realtime target.
The machine's load average is printed too: on a shared machine the bare share moves with it.

Then the pendant's own cost (``cpu``): the share of one core the pendant process uses on each
screen (process CPU time over wall time, all its threads, headless at 120x36), ``idle`` on a
cabinet at rest and ``running`` while the lemniscate runs again and again in AUTO with the CAN
frame monitor streaming; the peer is a bare API client receiving the same events (no UI).
Target: at most 10 % of one core on every screen in both.

    .venv/bin/python tests/benchmarks/bench_pendant.py --seconds 10 --cpu-seconds 4
    .venv/bin/python tests/benchmarks/bench_pendant.py --only-cpu
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from pendant.app import PendantApp  # noqa: E402
from pendant.connection import Connection  # noqa: E402
from pendant.processes import Cabinet, attach  # noqa: E402

LATE_SHARE_TARGET = 0.01  # realtime target: at most 1 % of cycles late
CPU_TARGET = 0.10  # the pendant's share of one core on any screen
SCREENS = ("help", "jog", "program", "run", "io", "alarms", "drives", "views")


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


JOG_PATTERN = ("q", "a")  # J1 plus for a while, then minus: the arm stays near home


async def drive_pendant(connection: Connection, seconds: float, screens: tuple[str, ...]) -> dict:
    """Run the real app headless and work it like an operator for ``seconds``: jog J1 with a
    key repeating at 25 Hz on the jog screen, and look at the other ``screens`` in turn."""
    app = PendantApp(connection)
    presses = 0
    async with app.run_test(size=(120, 36)) as pilot:
        deadline = time.monotonic() + 20
        while not (app.in_control and app.snapshot.connected) and time.monotonic() < deadline:
            await pilot.pause(0.05)
        app.action_toggle_servo()
        app.action_toggle_enabling()
        await pilot.pause(1.0)
        before = bus_counters(connection)
        start = time.monotonic()
        while time.monotonic() - start < seconds:
            i = int((time.monotonic() - start) / 1.0)
            mode = screens[i % len(screens)]
            if app.current_mode != mode:
                await app.switch_mode(mode)
            if mode == "jog":
                key = JOG_PATTERN[(i // len(screens)) % 2]
                app.screen.action_jog(1, 1 if key == "q" else -1)
                presses += 1
            await pilot.pause(0.04)
        after = bus_counters(connection)
        app.action_toggle_enabling()
        await pilot.pause(0.3)
    return {**phase_result(before, after, seconds), "jog_presses": presses, "screens": list(screens)}


def drive_script(connection: Connection, seconds: float) -> dict:
    """The same commands as the pendant phase from a bare API client (no UI): servo on, the
    enabling switch refreshed, continuous J1 jogs refreshed at 25 Hz."""
    class Sink:
        def post_message(self, message) -> None:
            pass

    connection.attach(Sink())
    connection.command("take_control")
    connection.command("servo_on")
    connection.enabling.set(True)
    time.sleep(1.0)
    before = bus_counters(connection)
    start = time.monotonic()
    presses = 0
    while time.monotonic() - start < seconds:
        i = int(time.monotonic() - start)
        connection.jog.press(mode="continuous", frame="joint", axis=1, direction=1 if i % 4 < 2 else -1, speed=25.0)
        presses += 1
        time.sleep(0.04)  # a key repeating at 25 Hz
    after = bus_counters(connection)
    connection.close()
    return {**phase_result(before, after, seconds), "jog_presses": presses}


def cpu_share(seconds: float) -> tuple[float, float]:
    """(process CPU s, wall s) counters to difference."""
    return time.process_time(), time.monotonic()


def share_since(start: tuple[float, float]) -> float:
    cpu, wall = cpu_share(0)
    return (cpu - start[0]) / max(wall - start[1], 1e-9)


def peer_cpu(connection: Connection, seconds: float) -> float:
    """The share of a core a bare API client takes to receive the same events (no UI)."""
    class Sink:
        def post_message(self, message) -> None:
            pass

    connection.attach(Sink())
    connection.command("monitor_frames", on=True)
    start = cpu_share(0)
    time.sleep(seconds)
    share = share_since(start)
    connection.close()
    return share


async def pendant_cpu(connection: Connection, seconds: float, running: bool) -> dict:
    """The pendant's share of one core on each screen, idle or with the lemniscate running and
    the frame monitor streaming."""
    app = PendantApp(connection)
    out: dict[str, float] = {}
    async with app.run_test(size=(120, 36)) as pilot:
        deadline = time.monotonic() + 20
        while not (app.in_control and app.snapshot.connected and app.programs) and time.monotonic() < deadline:
            await pilot.pause(0.05)
        if running:
            for name, args in (("reset", {}), ("servo_on", {}), ("set_mode", {"mode": "AUTO"}), ("set_override", {"percent": 100}),
                               ("load_program", {"program": "lemniscate"})):
                reply = await asyncio.to_thread(connection.command, name, **args)
                if not reply.ok:
                    raise SystemExit(f"{name}: {reply.error}")
        for screen in SCREENS:
            await app.switch_mode(screen)
            if running:  # the drives screen switches the monitor off when left: keep it streaming
                await asyncio.to_thread(connection.command, "monitor_frames", on=True)
            await pilot.pause(0.5)
            start = cpu_share(0)
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                if running and app.snapshot.state == "idle":  # done (or not started): run it again
                    await asyncio.to_thread(connection.command, "run", from_line=None)
                await pilot.pause(0.2)
            out[screen] = share_since(start)
        if running:
            await asyncio.to_thread(connection.command, "stop")
    connection.close()
    return out


def cpu_phases(cabinet: Cabinet, seconds: float) -> dict:
    idle = asyncio.run(pendant_cpu(attach(cabinet.host, cabinet.port), seconds, running=False))
    running = asyncio.run(pendant_cpu(attach(cabinet.host, cabinet.port), seconds, running=True))
    peer = peer_cpu(attach(cabinet.host, cabinet.port), seconds)
    worst = max([*idle.values(), *running.values()])
    return {"idle": idle, "running_lemniscate_with_frame_monitor": running, "peer_bare_client": peer,
            "worst": worst, "target": CPU_TARGET, "within_target": worst <= CPU_TARGET}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="length of each phase")
    parser.add_argument("--cpu-seconds", type=float, default=4.0, help="how long the CPU share is measured on each screen")
    parser.add_argument("--only-cpu", action="store_true", help="measure the pendant's CPU share only (no late-cycle phases)")
    args = parser.parse_args()
    programs = Path(tempfile.mkdtemp(prefix="bench-pendant-")) / "programs"
    shutil.copytree(REPO / "programs", programs)

    cabinet = Cabinet(programs=str(programs))
    cabinet.wait_ready()
    if args.only_cpu:
        try:
            cpu = cpu_phases(cabinet, args.cpu_seconds)
        finally:
            cabinet.shutdown()
        print(json.dumps({"benchmark": "pendant_cpu", "seconds_per_screen": args.cpu_seconds, "cpu": cpu,
                          "cpus": os.cpu_count(), "load_average_1min": os.getloadavg()[0]}))
        return
    results: dict[str, list[dict]] = {"bare": [], "script": [], "pendant": [], "pendant_monitor": []}
    try:
        for _ in range(2):  # twice, so that a drift of the machine's load shows as spread
            observer = attach(cabinet.host, cabinet.port)
            time.sleep(0.5)
            before = bus_counters(observer)
            time.sleep(args.seconds)  # nothing but the cabinet itself (and one silent observer)
            results["bare"].append(phase_result(before, bus_counters(observer), args.seconds))
            observer.close()
            results["script"].append(drive_script(attach(cabinet.host, cabinet.port), args.seconds))
            reset = attach(cabinet.host, cabinet.port)
            reset.command("take_control")
            reset.command("reset")
            reset.close()
            results["pendant"].append(asyncio.run(drive_pendant(attach(cabinet.host, cabinet.port), args.seconds, ("jog", "views", "jog", "program", "jog", "run"))))
            results["pendant_monitor"].append(asyncio.run(drive_pendant(attach(cabinet.host, cabinet.port), args.seconds, ("jog", "drives"))))
        cpu = cpu_phases(cabinet, args.cpu_seconds)
    finally:
        cabinet.shutdown()

    def summary(rows: list[dict]) -> dict:
        cycles = sum(r["cycles"] for r in rows)
        late = sum(r["late_cycles"] for r in rows)
        return {"late_share": late / cycles if cycles else None, "cycles": cycles, "late_cycles": late,
                "late_share_per_run": [r["late_share"] for r in rows], "jitter_p99_ms": [r["jitter_p99_ms"] for r in rows]}

    out = {name: summary(rows) for name, rows in results.items()}
    share = out["pendant"]["late_share"] or 0.0
    print(json.dumps({
        "benchmark": "pendant_late_cycles",
        "period_ms": 4.0,
        "seconds_per_phase": args.seconds,
        "target_late_share": LATE_SHARE_TARGET,
        **out,
        "pendant_minus_script": share - (out["script"]["late_share"] or 0.0),
        "pendant_within_target": share <= LATE_SHARE_TARGET,
        "peer": "bare cabinet, and the same commands from a bare API client (script), in the same run",
        "cpu": cpu,
        "cpus": os.cpu_count(),
        "load_average_1min": os.getloadavg()[0],
    }))


if __name__ == "__main__":
    main()
