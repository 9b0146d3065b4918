"""Share of late controller cycles with and without the pendant attached.

The cabinet runs as the pendant runs it by default: ``controller serve`` in its own process
(realtime clock, 4 ms). Phases of ``--seconds`` each, on the same cabinet, twice in turn:

1. ``bare``: only a silent observer session (the peer);
2. ``script``: the pendant's commands from a bare API client, no UI (servo on, the enabling
   switch refreshed every 80 ms, continuous J1 jogs refreshed at 25 Hz);
3. ``pendant``: the real app (headless, over the socket) doing the same while it shows the jog,
   views (plots at 10 Hz), program and run screens in turn;
4. ``pendant_monitor``: the same with the drives screen's CAN frame monitor on (the cabinet then
   sends the pendant, with each state event, the newest frames its filter passes: a screenful).

Prints one JSON object: per phase the share of late cycles (all runs pooled and per run) and the
jitter p99 the controller reports, and whether the pendant stays within the realtime target.
The machine's load average is printed too: on a shared machine the bare share moves with it.

Then the pendant's own cost (``cpu``): the share of one core the pendant process uses on each
screen (process CPU time over wall time, all its threads, headless at 120x36), ``idle`` on a
cabinet at rest, ``running`` while ``cell`` runs again and again in AUTO, and idle again after
one ``cell`` run (the run screen's cycle-time table). The CAN frames go to the pendant as it
asks for them: while the drives screen (its frame monitor) is shown, and only then, a screenful
per state event. The peer is a bare API client receiving the same events with the same frames
(no UI: ``monitor_frames`` with the rows the drives screen's monitor asked for). The load average
beside each phase tells how busy the machine was. Target: at most 10 % of one core on every
screen in every phase.

    .venv/bin/python tests/benchmarks/bench_pendant.py --seconds 10 --cpu-seconds 4
    .venv/bin/python tests/benchmarks/bench_pendant.py --only-cpu --screens drives,run
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import shutil
import signal
import subprocess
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
PROGRAM = "cell"   # the README's cell: CALLs pick_place and palletise (cycle times of three files)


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


def peer_cpu(connection: Connection, seconds: float, rows: int) -> float:
    """The share of a core a bare API client takes to receive the same events (no UI), the
    frames a monitor of ``rows`` rows gets."""
    class Sink:
        def post_message(self, message) -> None:
            pass

    connection.attach(Sink())
    connection.command("monitor_frames", on=True, rows=rows)
    start = cpu_share(0)
    time.sleep(seconds)
    share = share_since(start)
    connection.close()
    return share


async def pendant_cpu(connection: Connection, seconds: float, running: bool, after_run: bool = False,
                      screens: tuple[str, ...] = SCREENS) -> dict:
    """The pendant's share of one core on each screen, idle or with ``cell`` running;
    ``after_run``: idle after one run of ``cell`` (the run screen with its cycle-time table)."""
    app = PendantApp(connection)
    out: dict[str, float] = {}
    async with app.run_test(size=(120, 36)) as pilot:
        deadline = time.monotonic() + 20
        while not (app.in_control and app.snapshot.connected and app.programs) and time.monotonic() < deadline:
            await pilot.pause(0.05)
        if running or after_run:
            for name, args in (("reset", {}), ("servo_on", {}), ("set_mode", {"mode": "AUTO"}), ("set_override", {"percent": 100}),
                               ("load_program", {"program": PROGRAM})):
                reply = await asyncio.to_thread(connection.command, name, **args)
                if not reply.ok:
                    raise SystemExit(f"{name}: {reply.error}")
        if after_run:   # one whole cycle, so that the run screen has its table
            await asyncio.to_thread(connection.command, "run", from_line=None)
            end = time.monotonic() + 300
            while app.snapshot.program_state != "done" and time.monotonic() < end:
                await pilot.pause(0.2)
        for screen in screens:
            await app.switch_mode(screen)
            await pilot.pause(0.5)
            start = cpu_share(0)
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                if running and app.snapshot.state == "idle":  # done (or not started): run it again
                    await asyncio.to_thread(connection.command, "run", from_line=None)
                # the app runs as in a terminal: no pilot.pause, which waits on a callback through
                # every widget of the screen and forces a redraw each time (the help page's
                # hundreds of widgets: most of what its screen cost)
                await asyncio.sleep(0.2)
            out[screen] = share_since(start)
            out[f"{screen}_load_average"] = round(os.getloadavg()[0], 2)
            if screen == "drives":
                out["drives_monitor_rows"] = app.screen.query_one("#frame-monitor").size.height
        if running:
            await asyncio.to_thread(connection.command, "stop")
    connection.close()
    return out


def cpu_phases(cabinet: Cabinet, seconds: float, screens: tuple[str, ...] = SCREENS) -> dict:
    idle = asyncio.run(pendant_cpu(attach(cabinet.host, cabinet.port), seconds, running=False, screens=screens))
    running = asyncio.run(pendant_cpu(attach(cabinet.host, cabinet.port), seconds, running=True, screens=screens))
    after = asyncio.run(pendant_cpu(attach(cabinet.host, cabinet.port), seconds, running=False, after_run=True, screens=screens))
    peer = peer_cpu(attach(cabinet.host, cabinet.port), seconds, idle.get("drives_monitor_rows", 50))
    shares = [v for phase in (idle, running, after) for k, v in phase.items() if k in screens]
    worst = max(shares)
    return {"idle": idle, f"running_{PROGRAM}": running, f"idle_after_a_{PROGRAM}_run": after,
            "peer_bare_client_with_frames": peer, "worst": worst, "target": CPU_TARGET, "within_target": worst <= CPU_TARGET}



# --- the enabling watchdog on a loaded desktop -------------------------------------------------

HOG = "while True: pass"
LOAD_TESTS = ["-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/language", "tests/planner"]
WATCHDOG_SCREENS = ("jog", "run", "drives", "views", "program", "jog")


def loads(count_hogs: int = 2) -> list[subprocess.Popen]:
    """Two CPU hogs and a test suite beside the pendant (the suite is started again when it ends)."""
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "cwd": REPO}
    procs = [subprocess.Popen([sys.executable, "-c", HOG], **quiet) for _ in range(count_hogs)]
    procs.append(subprocess.Popen([sys.executable, *LOAD_TESTS], env={**os.environ, "PYTHONPATH": str(REPO)}, **quiet))
    return procs


def end(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        if p.poll() is None:
            p.kill()
        p.wait()


async def watchdog_under_load(cabinet: Cabinet, seconds: float) -> dict:
    """The real app holds the enabling switch (T1, servo on) for ``seconds`` while it renders
    its screens in turn beside two CPU hogs and a test suite; counted: the controller's watchdog
    releases (its log events). Scaled to 10 minutes when the window is shorter."""
    connection = attach(cabinet.host, cabinet.port)
    sends: list[tuple[float, float]] = []   # (sent, replied) monotonic of each enabling refresh
    command = connection.command

    def timed(name, **args):   # the bench watches the refreshes go out (the product is unchanged)
        sent = time.monotonic()
        result = command(name, **args)
        if name == "enabling" and args.get("state") == "enabled":
            sends.append((sent, time.monotonic()))
        return result

    connection.command = timed  # type: ignore[method-assign]
    app = PendantApp(connection)
    procs: list[subprocess.Popen] = []
    try:
        async with app.run_test(size=(120, 36)) as pilot:
            deadline = time.monotonic() + 30
            while not (app.in_control and app.snapshot.connected) and time.monotonic() < deadline:
                await pilot.pause(0.05)
            for name, args in (("reset", {}), ("set_mode", {"mode": "T1"}), ("servo_on", {})):
                await asyncio.to_thread(app.connection.command, name, **args)
            app.action_toggle_enabling()
            await pilot.pause(1.0)
            procs = loads()
            start, log_before = time.monotonic(), len(app.event_log)
            first = len(sends)
            suite = procs[-1]
            while time.monotonic() - start < seconds:
                screen = WATCHDOG_SCREENS[int(time.monotonic() - start) % len(WATCHDOG_SCREENS)]
                if app.current_mode != screen:
                    await app.switch_mode(screen)
                if suite.poll() is not None:   # the suite ended: another run beside the pendant
                    end([suite])
                    procs[-1] = suite = loads(0)[0]
                if not app.enabling_held:      # released by the controller: hold it again, as an operator does
                    app.action_toggle_enabling()
                await pilot.pause(0.1)
            wall = time.monotonic() - start
            releases = sum(1 for e in list(app.event_log)[log_before:] if "released by its watchdog" in e.text)
            window = sends[first:]
    finally:
        end(procs)
        app.connection.close()
    gaps = [b[0] - a[0] for a, b in zip(window, window[1:])]
    replies = [r - s_ for s_, r in window]
    return {"seconds": round(wall, 1), "releases": releases, "releases_per_10_min": round(releases * 600.0 / wall, 2),
            "refreshes": len(window), "refresh_gap_max_s": round(max(gaps, default=0.0), 3),
            "refresh_gaps_over_0.2_s": sum(g > 0.2 for g in gaps), "reply_max_s": round(max(replies, default=0.0), 3),
            "reply_p99_s": round(sorted(replies)[int(0.99 * (len(replies) - 1))], 3) if replies else None,
            "load": f"2 CPU hogs + pytest {' '.join(LOAD_TESTS[5:])} (restarted when done)", "cpus": os.cpu_count()}


STOPPER = """
import sys, time
from pendant.connection import Connection
from pendant.processes import attach
c = attach("127.0.0.1", int(sys.argv[1]))
class Sink:
    def post_message(self, m): pass
c.attach(Sink()); assert c.command("take_control", force=True).ok; c.command("servo_on")
c.enabling.set(True); print("held", flush=True); time.sleep(3600)
"""


def watchdog_when_the_pendant_stops(cabinet: Cabinet) -> dict:
    """A pendant process holding the switch is frozen (SIGSTOP): how long until the controller
    reports the switch released (an observer's state events)."""
    observer = attach(cabinet.host, cabinet.port)
    seen: list[tuple[float, str]] = []

    class Watch:
        def post_message(self, message) -> None:
            snap = observer.latest()
            seen.append((time.monotonic(), snap.enabling))

    observer.attach(Watch())
    proc = subprocess.Popen([sys.executable, "-c", STOPPER, str(cabinet.port)], stdout=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": str(REPO)}, cwd=REPO)
    try:
        proc.stdout.readline()
        end_wait = time.monotonic() + 10
        while not (seen and seen[-1][1] == "enabled") and time.monotonic() < end_wait:
            time.sleep(0.01)
        proc.send_signal(signal.SIGSTOP)
        stopped = time.monotonic()
        while time.monotonic() < stopped + 5 and not any(t > stopped and e != "enabled" for t, e in seen):
            time.sleep(0.01)
        released = next((t for t, e in seen if t > stopped and e != "enabled"), None)
    finally:
        proc.send_signal(signal.SIGCONT)
        proc.kill()
        proc.wait()
        observer.close()
    return {"released_after_s": None if released is None else round(released - stopped, 3), "watchdog_s": 0.25,
            "note": "seen by an observer at the state rate (20 Hz and more): up to one state period late"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="length of each phase")
    parser.add_argument("--cpu-seconds", type=float, default=4.0, help="how long the CPU share is measured on each screen")
    parser.add_argument("--only-cpu", action="store_true", help="measure the pendant's CPU share only (no late-cycle phases)")
    parser.add_argument("--screens", default=",".join(SCREENS), help=f"comma-separated screens the CPU share is measured on (default: all, {','.join(SCREENS)})")
    parser.add_argument("--watchdog-seconds", type=float, default=0.0,
                        help="only the enabling watchdog: hold the switch this long under two hogs and a test suite")
    args = parser.parse_args()
    screens = tuple(x.strip() for x in args.screens.split(",") if x.strip())
    unknown = sorted(set(screens) - set(SCREENS))
    if unknown or not screens:
        parser.error(f"--screens: {', '.join(unknown) or 'none given'}: choose from {', '.join(SCREENS)}")
    programs = Path(tempfile.mkdtemp(prefix="bench-pendant-")) / "programs"
    shutil.copytree(REPO / "programs", programs)

    cabinet = Cabinet(programs=str(programs))
    cabinet.wait_ready()
    if args.watchdog_seconds > 0:
        try:
            loaded = asyncio.run(watchdog_under_load(cabinet, args.watchdog_seconds))
            stop = watchdog_when_the_pendant_stops(cabinet)
        finally:
            cabinet.shutdown()
        print(json.dumps({"benchmark": "pendant_enabling_watchdog", "under_load": loaded, "pendant_stopped": stop,
                          "target_releases_per_10_min": 0, "load_average_1min": os.getloadavg()[0]}))
        return
    if args.only_cpu:
        try:
            cpu = cpu_phases(cabinet, args.cpu_seconds, screens)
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
        cpu = cpu_phases(cabinet, args.cpu_seconds, screens)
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
