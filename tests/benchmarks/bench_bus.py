"""Benchmark of the virtual CAN: lockstep speed, realtime timing, bus load, and the ceiling.

Prints one JSON object:

- ``lockstep_cycles_per_s``: full cycles (6 RPDOs, SYNC, 12 TPDOs, six CiA 402 drives with their
  axis models, master decoding) per wall-clock second; target >= 2000 (8x real time at 4 ms);
- ``ceiling_bare_python_can_cycles_per_s``: the peer, measured in the same run: a bare python-can
  loop with the same frames (stock virtual bus, a Notifier-driven responder, no CANopen, no
  model); ``ceiling_bare_python_can_one_thread_cycles_per_s`` the same frames with one thread
  playing both sides, as lockstep co-simulation does: the most a python-can virtual bus gives
  this frame pattern on this machine (``lockstep_share_of_ceiling`` is against this one);
- ``realtime_4ms`` / ``realtime_2ms``: share of cycles starting within 1 ms of their deadline
  (target >= 99.9 % at 4 ms), p50/p99/max start jitter, late cycles, overruns, stale TPDOs;
  the cycling thread runs under SCHED_FIFO (``realtime_priority`` says whether the OS granted it),
  as a real controller's interpolation task does; ``realtime_4ms_normal_priority`` is the same
  run without it;
- ``realtime_clock_only_4ms`` (and ``..._normal_priority``): the peer of the realtime runs,
  measured in the same run: the same deadline clock with no bus and no threads, i.e. the timing
  this machine allows at all;
- ``bus_load``: predicted nominal/worst-case load per period, and the measured per-cycle load;
- ``drive_modes``: a third-party canopen master (public API only) against node 1: SDO upload,
  RPDO + SYNC -> TPDO cycle, a profile-position move with the set-point handshake and homing
  (methods 35 and 19) round trips (see ``bench_drive_modes.py``); its peer measured in the same
  run, ``bare_python_can_round_trips``: the same SDO and PDO frames on stock python-can with a
  Notifier responder and no CANopen.
- ``drive_modes_cross_process``: the same master and figures with ``controller drives`` in a
  process of its own, the master connected over loopback with python-can's ``socketcand``
  interface (``controller drives --socketcand 0``; ``bench_cross_process``), next to the
  in-process ``drive_modes`` of the same run.

Usage: ``python tests/benchmarks/bench_bus.py [--realtime-seconds 60] [--lockstep-cycles 6000]
[--no-realtime]``
"""

from __future__ import annotations

import argparse
import json
import os
import struct
import sys
import threading
import time
import warnings

import can
import numpy as np

from controller.bus import CanopenMaster, predict_load
from controller.drives import emulate_drives
from controller.fieldbus.busload import BusLoadWarning
from controller.bus.clock import RealtimeClock, realtime_priority
from controller.bus.config import RPDO_BYTES, TPDO_BYTES
from controller.robot import load_robot

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_drive_modes import bench_bare_round_trips, bench_drive_modes  # noqa: E402


def trajectory(q0: np.ndarray, n: int, period: float) -> np.ndarray:
    t = np.arange(1, n + 1)[:, None] * period
    return q0 + np.radians([30, -20, 25, 40, 30, 60]) * np.sin(2 * np.pi * t / 2.0)


def bench_lockstep(robot, cycles: int) -> dict:
    with emulate_drives(robot, channel="bench-lockstep") as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel="bench-lockstep") as master:
            master.start()
            targets = trajectory(master.feedback.position.copy(), cycles, master.period)
            for q in targets[:200]:          # warm-up
                master.cycle(q)
            cpu, wall = time.process_time(), time.perf_counter()
            for q in targets[200:]:
                fb = master.cycle(q)
            wall = time.perf_counter() - wall
            cpu = time.process_time() - cpu
            stats = master.statistics()
            n = cycles - 200
            return {
                "lockstep_cycles_per_s": round(n / wall, 1),
                "lockstep_realtime_factor_at_4ms": round(n / wall * 0.004, 2),
                "lockstep_cpu_us_per_cycle": round(cpu / n * 1e6, 1),
                "lockstep_cycles_per_cpu_s": round(n / cpu, 1),   # what a core of its own would give
                "lockstep_cycles": n,
                "lockstep_all_enabled_at_end": fb.enabled,
                "lockstep_measured_load": round(stats.load, 4),
                "lockstep_measured_load_worst": round(stats.load_worst, 4),
                "lockstep_missing_tpdos": stats.missing_tpdos,
            }


def bench_bare_python_can(cycles: int) -> dict:
    """6 RPDOs + SYNC out, 12 TPDOs back, stock python-can virtual bus, nothing else."""
    channel = "bench-bare"
    master_bus = can.Bus(interface="virtual", channel=channel)
    drive_bus = can.Bus(interface="virtual", channel=channel)
    got = [0]
    done = threading.Event()
    tpdo = bytes(6)

    class Drives(can.Listener):
        def on_message_received(self, msg):
            if msg.arbitration_id == 0x080:
                for node in range(1, 7):
                    drive_bus.send(can.Message(arbitration_id=0x180 + node, data=tpdo, is_extended_id=False))
                    drive_bus.send(can.Message(arbitration_id=0x280 + node, data=tpdo, is_extended_id=False))

    class Master(can.Listener):
        def on_message_received(self, msg):
            got[0] += 1
            if got[0] == 12:
                done.set()

    notifiers = [can.Notifier(drive_bus, [Drives()], 0.05), can.Notifier(master_bus, [Master()], 0.05)]
    try:
        def one(k):
            got[0] = 0
            done.clear()
            for node in range(1, 7):
                master_bus.send(can.Message(arbitration_id=0x200 + node, data=struct.pack("<Hi", 0x0F, k),
                                            is_extended_id=False))
            master_bus.send(can.Message(arbitration_id=0x080, data=b"", is_extended_id=False))
            done.wait(1.0)
        for k in range(200):
            one(k)
        wall = time.perf_counter()
        for k in range(cycles):
            one(k)
        wall = time.perf_counter() - wall
    finally:
        for n in notifiers:
            n.stop()
        master_bus.shutdown()
        drive_bus.shutdown()
    return {"ceiling_bare_python_can_cycles_per_s": round(cycles / wall, 1)}


def bench_bare_single_thread(cycles: int) -> dict:
    """The same frames, stock virtual bus, one thread playing both sides (as lockstep does)."""
    channel = "bench-bare-1"
    master_bus = can.Bus(interface="virtual", channel=channel)
    drive_bus = can.Bus(interface="virtual", channel=channel)
    tpdo = bytes(6)
    try:
        def one(k):
            for node in range(1, 7):
                master_bus.send(can.Message(arbitration_id=0x200 + node, data=struct.pack("<Hi", 0x0F, k),
                                            is_extended_id=False))
            master_bus.send(can.Message(arbitration_id=0x080, data=b"", is_extended_id=False))
            while (msg := drive_bus.recv(0.0)) is not None:
                if msg.arbitration_id == 0x080:
                    for node in range(1, 7):
                        drive_bus.send(can.Message(arbitration_id=0x180 + node, data=tpdo, is_extended_id=False))
                        drive_bus.send(can.Message(arbitration_id=0x280 + node, data=tpdo, is_extended_id=False))
            got = 0
            while got < 12 and master_bus.recv(0.0) is not None:
                got += 1
        for k in range(200):
            one(k)
        wall, cpu = time.perf_counter(), time.process_time()
        for k in range(cycles):
            one(k)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    finally:
        master_bus.shutdown()
        drive_bus.shutdown()
    return {"ceiling_bare_python_can_one_thread_cycles_per_s": round(cycles / wall, 1),
            "ceiling_bare_python_can_one_thread_cycles_per_cpu_s": round(cycles / cpu, 1)}


def bench_cross_process(robot) -> dict:
    """``drive_modes``'s round trips with the drives in another process, reached over loopback."""
    import tempfile

    from controller.canbridge.process import DrivesProcess
    with tempfile.TemporaryDirectory() as parameters, DrivesProcess("--parameter-dir", parameters) as drives:
        return bench_drive_modes(robot, bus=drives.bus_options(), eds=drives.eds)


def bench_realtime(robot, period: float, seconds: float, priority: bool = True) -> dict:
    name = f"bench-rt-{period * 1e3:g}-{int(priority)}"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BusLoadWarning)
        with emulate_drives(robot, channel=name) as drives:
            # a busy machine stalls a Python process for tens of ms now and then; the drives'
            # SYNC watchdog is set to 100 ms so that such a stall shows as late cycles, not as
            # drives in FAULT for the rest of the run
            patience = max(3, round(0.1 / period))
            with CanopenMaster(robot, simulation=drives.simulation, channel=name, clock="realtime", period=period,
                               sync_timeout_periods=patience, heartbeat_timeout=0.5) as master:
                master.start()
                cycles = int(seconds / period)
                targets = trajectory(master.feedback.position.copy(), cycles, period)
                master.clock.reset_statistics()  # measure from here: start-up is not cyclic
                missing0 = master.statistics().missing_tpdos
                with realtime_priority(enabled=priority) as granted:
                    for q in targets:
                        master.cycle(q)
                p50, p99, worst, on_time = master.clock.jitter_stats(fresh=True)
                stats = master.statistics()
                return {
                    "period_ms": period * 1e3,
                    "realtime_priority": granted,
                    "sync_timeout_periods": patience,
                    "seconds": seconds,
                    "cycles": cycles,
                    "on_time_share_within_1ms": round(on_time, 5),
                    "jitter_p50_ms": round(p50 * 1e3, 4),
                    "jitter_p99_ms": round(p99 * 1e3, 4),
                    "jitter_max_ms": round(worst * 1e3, 3),
                    "late_cycles": stats.late_cycles,
                    "overruns": stats.overruns,
                    "stale_tpdos": stats.missing_tpdos - missing0,
                    "measured_load_last_cycle": round(stats.load, 4),
                    "measured_load_mean": round(stats.bits / (stats.cycles * period * 1_000_000), 4),
                    "alarms": [str(a) for a in master.active_alarms],
                }


def bench_clock_only(period: float, seconds: float, priority: bool = True) -> dict:
    """The machine's own ceiling for realtime timing: the same clock, no bus, no threads."""
    clock = RealtimeClock(period)
    with realtime_priority(enabled=priority) as granted:
        for _ in range(int(seconds / period)):
            clock.wait()
            clock.advance()
    p50, p99, worst, on_time = clock.jitter_stats(fresh=True)
    return {"period_ms": period * 1e3, "realtime_priority": granted, "seconds": seconds,
            "on_time_share_within_1ms": round(on_time, 5),
            "jitter_p50_ms": round(p50 * 1e3, 4), "jitter_p99_ms": round(p99 * 1e3, 4),
            "jitter_max_ms": round(worst * 1e3, 3), "overruns": clock.overruns}


def bus_load_table() -> dict:
    table = {}
    for ms in (1, 2, 3, 4, 8, 16):
        est = predict_load(6, ms * 1e-3, 1_000_000, RPDO_BYTES, TPDO_BYTES, 0.05)
        table[f"{ms}ms"] = {"nominal": round(est.nominal, 4), "worst": round(est.worst, 4),
                            "fits": est.fits, "frames_per_cycle": round(est.frames_per_cycle, 2)}
    return table


def main() -> None:
    # as the virtual controller does on the realtime clock: the cycling thread gets the
    # interpreter back within a fraction of a period when a bus thread runs Python code
    sys.setswitchinterval(0.0005)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--realtime-seconds", type=float, default=60.0)
    parser.add_argument("--lockstep-cycles", type=int, default=6000)
    parser.add_argument("--no-realtime", action="store_true", help="skip the realtime runs")
    args = parser.parse_args()
    robot = load_robot("sr4c")
    result = {"benchmark": "bus", "load_average_at_start": os.getloadavg()[0], "cpus": os.cpu_count()}
    result.update(bench_lockstep(robot, args.lockstep_cycles))
    result.update(bench_bare_python_can(args.lockstep_cycles - 200))
    result.update(bench_bare_single_thread(args.lockstep_cycles - 200))
    result["lockstep_share_of_ceiling"] = round(
        result["lockstep_cycles_per_s"] / result["ceiling_bare_python_can_one_thread_cycles_per_s"], 3)
    result["lockstep_cpu_share_of_ceiling"] = round(
        result["lockstep_cycles_per_cpu_s"] / result["ceiling_bare_python_can_one_thread_cycles_per_cpu_s"], 3)
    result["drive_modes"] = bench_drive_modes(robot)
    result["drive_modes_cross_process"] = bench_cross_process(robot)
    result["bare_python_can_round_trips"] = bench_bare_round_trips()
    if not args.no_realtime:
        result["realtime_4ms"] = bench_realtime(robot, 0.004, args.realtime_seconds)
        result["realtime_2ms"] = bench_realtime(robot, 0.002, args.realtime_seconds)
        result["realtime_4ms_normal_priority"] = bench_realtime(robot, 0.004, args.realtime_seconds,
                                                                priority=False)
        result["realtime_clock_only_4ms"] = bench_clock_only(0.004, args.realtime_seconds)
        result["realtime_clock_only_4ms_normal_priority"] = bench_clock_only(0.004, args.realtime_seconds,
                                                                             priority=False)
    result["bus_load"] = bus_load_table()
    result["load_average_at_end"] = os.getloadavg()[0]
    print(json.dumps(result))


if __name__ == "__main__":
    main()
