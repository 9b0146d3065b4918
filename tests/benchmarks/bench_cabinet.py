"""The cabinet's cyclic task under load from other sessions, next to the bare deadline clock.

``controller serve`` runs as users run it (realtime clock, 4 ms, the motion kernel in a process
of its own). Phases of ``--seconds`` each; in each, the bare deadline clock
(:class:`controller.bus.clock.RealtimeClock` alone in a process, SCHED_FIFO where granted, no
bus, no work) is measured beside the cabinet, over the same seconds and under the same load (on
a shared machine, a VM, how late a wake-up comes changes from one minute to the next: two
windows one after the other would compare different weather):

- ``rest``: servo on, nothing moves;
- ``program``: the lemniscate in AUTO, over and over;
- ``idle_connections``: 200 connections that never send anything;
- ``observer_check``: an observer session checking a 1.8 MB program again and again;
- ``get_state_flood``: a client sending get_state as fast as it can without reading replies;
- ``cpu_hogs``: two processes spinning on the CPU;
- ``observers_get_statistics``, ``observers_get_state``: 60 observer connections, each sending
  ``get_statistics`` (or ``get_state``) as fast as its replies come (issue 25: 40 of them took
  the E-stop round trip to 128-821 ms and the late cycles to 9-25 %).

In ``rest`` and the two observer floods the controlling session presses and releases the E-stop
over and over (reset and servo on between): its round trip (press to reply, p50/p99/max) is
printed beside the late cycles (target: p99 <= 50 ms on a quiet host; the host's steal beside it).

The emulated drives are co-simulated in the kernel's thread (no thread hand-over per frame);
the CPU they take there is measured separately (``plant_cpu_seconds``) and reported beside the
total, since a real cabinet's CPU would not include its drives.

Per phase: the share of late cycles and the jitter p99 (from the kernel's start-jitter
histogram, ``get_statistics``), overruns, and whether any fault or alarm came up; the bare
clock's share and p99 beside them. Then the cabinet's CPU (kernel, service and planning
processes together, % of one core): servo off with no client, and servo on with one pendant-like
client attached (events read, enabling refreshed), next to the bare clock's own CPU (what
waiting for 250 deadlines a second costs on this machine) and the CPU of one kernel cycle run
back to back and after sleeping the rest of a period (``cycle_cpu``: on a shared machine the
sleep costs the cycle its caches, and the realtime cabinet always sleeps). Prints one JSON object.

    python tests/benchmarks/bench_cabinet.py --seconds 10
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from controller.runtime.wire.client import ControllerClient  # noqa: E402
from timing import cpu_per_call_us, stolen_seconds  # noqa: E402

PERIOD = 0.004
LATE = 0.001          # a cycle starting later than this after its deadline is late [s]
OBSERVERS = 60        # connections of an observer flood
ESTOP_TARGET_MS = 50.0   # the controlling session's E-stop round trip, p99, on a quiet host
ESTOP_PHASES = ("rest", "observers_get_statistics", "observers_get_state")
TARGET_PP = 0.1       # the cabinet's late share may exceed the bare clock's by this (percentage points)
CPU_TARGET = 10.0     # % of one core, idle


# --- the bare clock -----------------------------------------------------------------------------

def _bare_clock(seconds: float, out) -> None:
    from controller.bus.clock import HISTOGRAM_BIN, RealtimeClock, realtime_priority

    clock = RealtimeClock(PERIOD, LATE)
    with realtime_priority() as granted:
        out.put("started")
        cpu0, t0 = time.process_time(), time.perf_counter()
        end = t0 + seconds
        while time.perf_counter() < end:
            clock.wait()
            clock.advance()
        cpu_pct = 100 * (time.process_time() - cpu0) / (time.perf_counter() - t0)
    out.put({"cycles": sum(clock.histogram), "late_cycles": clock.late_cycles,
             "overruns": clock.overruns, "histogram": clock.histogram, "bin_ms": HISTOGRAM_BIN * 1e3,
             "sched_fifo": granted, "cpu_pct": round(cpu_pct, 2)})


class BareClock:
    """The bare deadline clock in a process of its own, for ``seconds`` from :meth:`start`."""

    def __init__(self, seconds: float):
        ctx = multiprocessing.get_context("spawn")
        self.seconds = seconds
        self._queue = ctx.Queue()
        self._process = ctx.Process(target=_bare_clock, args=(seconds, self._queue))

    def start(self) -> "BareClock":
        """Returns once its first deadline is about to be waited for."""
        self._process.start()
        if self._queue.get(timeout=60) != "started":
            raise SystemExit("the bare clock did not start")
        return self

    def result(self) -> dict:
        result = self._queue.get(timeout=self.seconds + 30)
        self._process.join()
        out = summarise(result["cycles"], result["late_cycles"], result["overruns"], result["histogram"],
                        result["bin_ms"])
        out["cpu_pct"] = result["cpu_pct"]   # waiting for deadlines alone costs this much of a core here
        return out


def bare_clock(seconds: float) -> dict:
    return BareClock(seconds).start().result()


def cycle_cost(cycles: int = 1000) -> dict:
    """The CPU of one kernel cycle (servo off, emulated drives co-simulated) run back to back
    (warm caches) and with the rest of a 4 ms period slept between cycles (as the realtime
    cabinet runs): on a machine shared with others (a VM) the sleep costs the cycle its caches
    (``bench_host.py`` measures that for other kinds of work too)."""
    from controller.runtime.kernel.process import KernelConfig, build_kernel

    cell, kernel = build_kernel(KernelConfig(robot="sr4c", clock="lockstep"), lambda kind, data: None)
    try:
        out = {"back_to_back_us": round(cpu_per_call_us(kernel.cycle, cycles), 1),
               "after_sleeping_us": round(cpu_per_call_us(kernel.cycle, cycles, PERIOD - 0.0003), 1)}
        out["ratio"] = round(out["after_sleeping_us"] / out["back_to_back_us"], 2)
        return out
    finally:
        cell.shutdown()
        kernel.shutdown()


def p99_ms(histogram: list[int], bin_ms: float) -> float:
    total = sum(histogram)
    if total == 0:
        return 0.0
    need, seen = 0.99 * total, 0
    for i, n in enumerate(histogram):
        seen += n
        if seen >= need:
            return round((i + 1) * bin_ms, 3)
    return round(len(histogram) * bin_ms, 3)


def summarise(cycles: int, late: int, overruns: int, histogram: list[int], bin_ms: float) -> dict:
    return {"cycles": cycles, "late_cycles": late, "overruns": overruns,
            "late_share_pct": round(100.0 * late / cycles, 3) if cycles else None,
            "jitter_p99_ms": p99_ms(histogram, bin_ms)}


# --- the cabinet ------------------------------------------------------------------------------------

class Served:
    def __init__(self, programs: Path):
        self.port = _free_port()
        self.proc = subprocess.Popen([sys.executable, "-m", "controller", "serve", "--port", str(self.port),
                                      "--programs", str(programs)], stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, cwd=REPO)
        line = self.proc.stdout.readline()
        if "listening" not in line:
            raise SystemExit(f"controller serve did not start: {line}{self.proc.stdout.read()}")
        threading.Thread(target=self.proc.stdout.read, daemon=True).start()

    def client(self) -> ControllerClient:
        return ControllerClient("127.0.0.1", self.port, timeout=30.0)

    def pids(self) -> list[int]:
        """The serve process and its children (kernel, planner)."""
        out = [self.proc.pid]
        for entry in Path("/proc").iterdir():
            if entry.name.isdigit():
                try:
                    stat = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                except OSError:
                    continue
                if int(stat[1]) == self.proc.pid:
                    out.append(int(entry.name))
        return out

    def cpu_seconds(self) -> float:
        total = 0.0
        tick = os.sysconf("SC_CLK_TCK")
        for pid in self.pids():
            try:
                stat = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            total += (int(stat[11]) + int(stat[12])) / tick
        return total

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def statistics(client: ControllerClient) -> dict:
    reply = client.command("get_statistics")
    if not reply.ok:
        raise SystemExit(f"get_statistics: {reply.error}")
    return reply.data


def window(before: dict, after: dict) -> dict:
    hist = [a - b for a, b in zip(after["jitter_histogram"], before["jitter_histogram"])]
    out = summarise(after["cycles"] - before["cycles"], after["late_cycles"] - before["late_cycles"],
                    after["overruns"] - before["overruns"], hist, after["bin_ms"])
    # why: the cycle's wait began after its deadline (the work before overran) or it woke late
    out["late_after_work"] = after["late_after_work"] - before["late_after_work"]
    out["longest_work_ms_so_far"] = after.get("longest_work_ms")   # [wall, the thread's CPU] of it
    # cycles whose work took over 2 ms: [the thread busy, the thread held (preempted, waiting)]
    out["long_works"] = [a - b for a, b in zip(after["long_works"], before["long_works"])]
    if after.get("gc") and before.get("gc"):   # collections in the kernel's process, the longest so far
        out["gc_collections"] = [a - b for a, b in zip(after["gc"]["collections"], before["gc"]["collections"])]
        out["gc_longest_ms_so_far"] = after["gc"]["longest_ms"]
    out["slowest_commands_so_far"] = after.get("slowest_commands")
    return out


# --- loads --------------------------------------------------------------------------------------------

class Load:
    def __init__(self):
        self.stop = threading.Event()
        self.threads: list[threading.Thread] = []
        self.procs: list[subprocess.Popen] = []
        self.sockets: list[socket.socket] = []

    def thread(self, fn) -> None:
        t = threading.Thread(target=fn, daemon=True)
        t.start()
        self.threads.append(t)

    def end(self) -> None:
        self.stop.set()
        for p in self.procs:
            p.kill()
            p.wait()
        for s in self.sockets:
            s.close()
        for t in self.threads:
            t.join(10)


def big_program() -> str:
    body = "".join(f"  MOVJ P{i % 3} VJ=10% FINE\n" for i in range(150_000))
    text = ("PROGRAM big\n" + body + "END\n\nPOINTS\n  P0 = JOINT(0, 0, 0, 0, 30, 0)\n"
            "  P1 = JOINT(10, 0, 0, 0, 30, 0)\n  P2 = JOINT(-10, 0, 0, 0, 30, 0)\n")
    return text


OBSERVER_FLOOD = """
import sys, threading, time
from controller.runtime.wire.client import ControllerClient
port, method, n = int(sys.argv[1]), sys.argv[2], int(sys.argv[3])
def observer():
    try:
        with ControllerClient("127.0.0.1", port, timeout=60) as c:
            while True:
                c.command(method)
    except Exception:
        pass
for _ in range(n):
    threading.Thread(target=observer, daemon=True).start()
time.sleep(3600)
"""


def start_load(name: str, served: Served, operator: ControllerClient) -> Load:
    load = Load()
    if name == "program":
        operator.command("set_mode", mode="AUTO")
        operator.command("load_program", program="lemniscate")

        def runner():
            while not load.stop.is_set():
                if operator.command("get_state").data.get("state") == "idle":
                    operator.command("run")
                load.stop.wait(0.2)
        load.thread(runner)
    elif name == "idle_connections":
        for _ in range(200):
            load.sockets.append(socket.create_connection(("127.0.0.1", served.port)))
    elif name == "observer_check":
        text = big_program()

        def checker():
            with served.client() as observer:
                observer.timeout = 120.0
                while not load.stop.is_set():
                    observer.command("check_program", text=text)
        load.thread(checker)
    elif name == "get_state_flood":
        line = b'{"jsonrpc":"2.0","id":1,"method":"get_state"}\n' * 64

        def flooder():
            while not load.stop.is_set():
                try:
                    with socket.create_connection(("127.0.0.1", served.port)) as s:
                        while not load.stop.is_set():
                            s.sendall(line)
                except OSError:
                    load.stop.wait(0.01)     # disconnected for not reading: come back
        load.thread(flooder)
    elif name in ("observers_get_statistics", "observers_get_state"):
        # a process of their own, as an attacker's would be (threads here would measure this
        # script's own interpreter lock beside the cabinet's)
        load.procs.append(subprocess.Popen([sys.executable, "-c", OBSERVER_FLOOD, str(served.port),
                                            name.split("_", 1)[1], str(OBSERVERS)], cwd=REPO,
                                           env={**os.environ, "PYTHONPATH": str(REPO)}))
    elif name == "cpu_hogs":
        for _ in range(2):
            load.procs.append(subprocess.Popen([sys.executable, "-c", "while True: pass"]))
    return load


def end_load(name: str, load: Load, operator: ControllerClient) -> None:
    load.end()
    if name == "program":
        operator.command("stop")
        deadline = time.monotonic() + 10
        while operator.command("get_state").data.get("state") != "idle" and time.monotonic() < deadline:
            time.sleep(0.05)
        operator.command("set_mode", mode="T1")


def estop_round_trips(operator: ControllerClient, seconds: float) -> dict:
    """Press the E-stop, release it, reset, servo on, again and again for ``seconds``: the
    press's round trip [ms] (p50, p99, max over the presses)."""
    trips = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        t0 = time.perf_counter()
        reply = operator.command("estop", pressed=True)
        trips.append((time.perf_counter() - t0) * 1e3)
        if not reply.ok:
            raise SystemExit(f"estop: {reply.error}")
        operator.command("estop", pressed=False)
        operator.command("reset")
        operator.command("servo_on")
        time.sleep(0.1)
    trips.sort()
    pick = lambda q: round(trips[min(len(trips) - 1, int(q * len(trips)))], 1)   # noqa: E731
    return {"presses": len(trips), "p50_ms": pick(0.5), "p99_ms": pick(0.99), "max_ms": round(trips[-1], 1)}


def faults_and_alarms(client: ControllerClient, after_id: int = 0) -> dict:
    """The state, and the alarms raised after alarm ``after_id``."""
    snap = client.command("get_state").data
    return {"state": snap.get("state"), "hold_reason": snap.get("hold_reason"),
            "alarms": [f"{a['code']} {a['text']}" for a in snap.get("alarms", []) if a["id"] > after_id]}


def last_alarm_id(client: ControllerClient) -> int:
    return max((a["id"] for a in client.command("get_state").data.get("alarms", [])), default=0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--phases", default="rest,program,idle_connections,observer_check,get_state_flood,"
                                            "observers_get_statistics,observers_get_state,cpu_hogs")
    args = parser.parse_args()
    programs = Path(tempfile.mkdtemp(prefix="bench-cabinet-"))
    for prg in (REPO / "programs").glob("*.prg"):
        (programs / prg.name).write_text(prg.read_text())
    out: dict = {"period_ms": PERIOD * 1e3, "seconds": args.seconds, "late_after_ms": LATE * 1e3,
                 "load_average": os.getloadavg(), "phases": {}}

    served = Served(programs)
    try:
        time.sleep(2.0)
        out["startup"] = faults_and_alarms(served.client())
        # idle CPU, servo off, no client (a client connects only to read the counters before and after)
        with served.client() as probe:
            p0 = statistics(probe)["plant_cpu_seconds"]
        c0, t0, s0 = served.cpu_seconds(), time.monotonic(), stolen_seconds()
        time.sleep(args.seconds)
        c1, t1, s1 = served.cpu_seconds(), time.monotonic(), stolen_seconds()
        with served.client() as probe:
            p1 = statistics(probe)["plant_cpu_seconds"]
        # what the host stole meanwhile: the CPU figures are a quiet host's only where this is ~0
        out["cpu_stolen_by_the_host_pct"] = {"servo_off": round(100 * (s1 - s0) / (t1 - t0), 2)}
        out["cpu_idle_servo_off_pct"] = round(100 * (c1 - c0) / (t1 - t0), 1)
        out["cpu_idle_servo_off_plant_pct"] = round(100 * (p1 - p0) / (t1 - t0), 1)

        with served.client() as operator:
            assert operator.command("take_control").ok
            assert operator.command("servo_on").ok
            # one pendant-like client: reads every event, refreshes nothing moving
            p0 = statistics(operator)["plant_cpu_seconds"]
            c0, t0, s0 = served.cpu_seconds(), time.monotonic(), stolen_seconds()
            end = t0 + args.seconds
            while time.monotonic() < end:
                while not operator.events().empty():
                    operator.events().get_nowait()
                time.sleep(0.05)
            c1, t1, s1 = served.cpu_seconds(), time.monotonic(), stolen_seconds()
            out["cpu_stolen_by_the_host_pct"]["servo_on_one_client"] = round(100 * (s1 - s0) / (t1 - t0), 2)
            p1 = statistics(operator)["plant_cpu_seconds"]
            out["cpu_servo_on_one_client_pct"] = round(100 * (c1 - c0) / (t1 - t0), 1)
            out["cpu_servo_on_one_client_plant_pct"] = round(100 * (p1 - p0) / (t1 - t0), 1)

            for name in args.phases.split(","):
                seen = last_alarm_id(operator)
                load = start_load(name, served, operator)
                try:
                    time.sleep(0.5)
                    # the bare clock runs beside the cabinet, over the same seconds: on a shared
                    # machine how late a wake-up comes changes from minute to minute
                    clock = BareClock(args.seconds).start()
                    before, stolen0, t0 = statistics(operator), stolen_seconds(), time.monotonic()
                    trips = estop_round_trips(operator, args.seconds) if name in ESTOP_PHASES else None
                    time.sleep(max(0.0, t0 + args.seconds - time.monotonic()))
                    after, stolen1, t1 = statistics(operator), stolen_seconds(), time.monotonic()
                    bare = clock.result()
                finally:
                    end_load(name, load, operator)
                cab = window(before, after)
                health = faults_and_alarms(operator, seen)
                if trips:                            # the presses' own alarms are not the load's
                    health["alarms"] = [a for a in health["alarms"] if not a.startswith("0xFF02")]
                delta = (cab["late_share_pct"] or 0) - (bare["late_share_pct"] or 0)
                out["phases"][name] = {"cabinet": cab, "bare_clock": bare, "state_after": health["state"],
                                       "hold_reason_after": health["hold_reason"],
                                       "stolen_by_the_host_pct": round(100 * (stolen1 - stolen0) / (t1 - t0), 2),
                                       "alarms": health["alarms"], "late_share_above_bare_pp": round(delta, 3),
                                       **({"estop_round_trip": {**trips, "target_p99_ms": ESTOP_TARGET_MS}}
                                          if trips else {}),
                                       "meets_target": delta <= TARGET_PP and not health["alarms"]
                                       and health["state"] not in ("fault", "estop")}
                operator.command("reset")
                if operator.command("get_state").data.get("state") == "servo_off":
                    operator.command("servo_on")
    finally:
        served.stop()
    out["cpu_target_pct"] = CPU_TARGET
    out["cpu_bare_clock_pct"] = bare_clock(min(args.seconds, 10.0))["cpu_pct"]
    out["cycle_cpu"] = cycle_cost()
    # The emulated drives run inside the kernel's thread (co-simulated), but they are the plant,
    # not the cabinet: a real cabinet's CPU excludes them. The target is judged on the cabinet
    # (kernel, master, services; the drives' own watchdog thread still counted in it), and the
    # total with the co-simulated drives is given beside it.
    out["cpu_without_plant_pct"] = {
        "servo_off": round(out["cpu_idle_servo_off_pct"] - out["cpu_idle_servo_off_plant_pct"], 1),
        "servo_on_one_client": round(out["cpu_servo_on_one_client_pct"] - out["cpu_servo_on_one_client_plant_pct"], 1)}
    out["meets_cpu_target"] = max(out["cpu_without_plant_pct"].values()) <= CPU_TARGET
    out["meets_cpu_target_with_emulated_drives"] = max(out.get("cpu_idle_servo_off_pct", 1e9),
                                                       out.get("cpu_servo_on_one_client_pct", 1e9)) <= CPU_TARGET
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
