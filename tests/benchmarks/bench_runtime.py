"""Benchmark of the virtual controller: the lemniscate in lockstep, and command-to-motion latency.

Prints one JSON object:

- ``lemniscate_lockstep``: ``programs/lemniscate.prg`` run end to end through the cabinet (API,
  interpreter, planner, time-scaled executor, CANopen master, six emulated drives):
  simulated seconds, wall seconds, ``realtime_factor`` (simulated / wall, > 1 is faster than real
  time), wall ms per cycle, max planned-vs-measured path deviation (mm), max following error;
- ``peer_bus_only_lockstep``: the peer, measured in the same run: the same number of bare
  ``CanopenMaster.cycle`` calls (no runtime), i.e. what the bus alone costs per cycle; the
  runtime's own share is the difference;
- ``latency_lockstep``: from a command to the first setpoint that moves, in cycles and simulated
  ms: a continuous jog and a program start (MOVJ, planning included at zero simulated time);
- ``latency_realtime``: the same in wall-clock ms on the realtime clock (median and max of N),
  next to its floor, the interpolation period (a command lands between two cycles).

Usage: ``python tests/benchmarks/bench_runtime.py [--trials 10]``
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from controller.bus import CanopenMaster
from controller.drives import emulate_drives
from controller.robot import load_robot
from controller.runtime.service.run_to_end import run_to_end
from controller.runtime import VirtualController
from controller.runtime.kernel.states import State

ROOT = Path(__file__).resolve().parents[2]
LINE = """PROGRAM line
  MOVJ A VJ=20% FINE
END

POINTS
  A = JOINT(10, 0, 0, 0, 30, 0)
"""


def lemniscate(robot) -> dict:
    with VirtualController(robot, programs_dir=ROOT / "programs", clock="lockstep",
                           channel=f"bench-rt-{os.getpid()}") as cabinet:
        summary, _ = run_to_end(cabinet, "lemniscate")
    return {
        "result": summary.result,
        "simulated_s": round(summary.cycle_time, 3),
        "wall_s": round(summary.wall_time, 3),
        "cycles": summary.cycles,
        "realtime_factor": round(summary.realtime_factor, 2),
        "wall_ms_per_cycle": round(summary.loop_time * 1e3, 3),
        "max_path_deviation_mm": round(summary.max_deviation * 1e3, 4),
        "max_following_error_deg": [round(float(np.degrees(v)), 4) for v in summary.max_following_error],
    }


def bus_only(robot, cycles: int) -> dict:
    channel = f"bench-rt-bus-{os.getpid()}"
    with emulate_drives(robot, interface="virtual", channel=channel) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, interface="virtual", channel=channel, clock="lockstep") as master:
            master.start()
            q = master.feedback.position.copy()
            t0 = time.perf_counter()
            for _ in range(cycles):
                master.cycle(q)
            wall = time.perf_counter() - t0
            master.disable()
    return {"cycles": cycles, "wall_s": round(wall, 3), "wall_ms_per_cycle": round(wall / cycles * 1e3, 3),
            "realtime_factor": round(cycles * 0.004 / wall, 2)}


def _moving(cabinet, q0) -> bool:
    return bool(np.abs(cabinet.kernel.supervisor.q_cmd - q0).max() > 1e-12)


def latency_lockstep(robot, programs: Path) -> dict:
    out = {}
    with VirtualController(robot, programs_dir=programs, clock="lockstep", channel=f"bench-rt-lat-{os.getpid()}") as c:
        s = c.connect()
        for name, args in (("take_control", {}), ("servo_on", {}), ("set_mode", {"mode": "T1"}),
                           ("enabling", {"state": "enabled"})):
            assert s.command(name, **args).ok
        c.advance(0.02)
        q0, n0 = c.kernel.supervisor.q_cmd.copy(), c.kernel.master.cycle_count
        assert s.command("jog", frame="joint", axis=1, direction=1).ok
        c.run_until(lambda: _moving(c, q0), 1.0)
        out["jog_cycles"] = c.kernel.master.cycle_count - n0
        assert s.command("jog_stop").ok
        c.run_until(lambda: c.kernel.machine.state == State.IDLE, 1.0)
        assert s.command("set_mode", mode="AUTO").ok and s.command("load_program", program="line").ok
        q0, n0 = c.kernel.supervisor.q_cmd.copy(), c.kernel.master.cycle_count
        assert s.command("run").ok
        c.run_until(lambda: _moving(c, q0), 1.0)
        out["run_cycles"] = c.kernel.master.cycle_count - n0
        out["jog_ms"] = round(out["jog_cycles"] * c.period * 1e3, 3)
        out["run_ms"] = round(out["run_cycles"] * c.period * 1e3, 3)
    return out


def _recover(c, s) -> bool:
    """After a fault of the loaded machine (late SYNCs): reset and servo on; True if it faulted."""
    if c.kernel.machine.state not in (State.FAULT, State.ESTOP):
        return False
    s.command("reset")
    s.command("servo_on")
    if c.kernel.machine.state == State.HELD:
        s.command("stop")
    c.run_until(lambda: c.kernel.machine.state == State.IDLE, 5.0)
    return True


def _first_motion(c, q0, t0, limit) -> float | None:
    while time.perf_counter() - t0 < limit:
        if _moving(c, q0):
            return time.perf_counter() - t0
        time.sleep(0.0005)
    return None


def latency_realtime(robot, programs: Path, trials: int) -> dict:
    jog, run, faults = [], [], 0
    with VirtualController("sr4c", programs_dir=programs, clock="realtime", channel=f"bench-rt-rt-{os.getpid()}") as c:
        s = c.connect()
        for name, args in (("take_control", {}), ("servo_on", {}), ("set_mode", {"mode": "T1"})):
            assert s.command(name, **args).ok, name
        for k in range(trials):
            s.command("enabling", state="enabled")
            q0 = c.kernel.supervisor.q_cmd.copy()
            t0 = time.perf_counter()
            if s.command("jog", frame="joint", axis=1, direction=1 if k % 2 == 0 else -1, speed=20).ok:
                dt = _first_motion(c, q0, t0, 1.0)
                if dt is not None:
                    jog.append(dt)
            s.command("jog_stop")
            c.run_until(lambda: c.kernel.machine.state != State.JOGGING, 2.0)
            faults += _recover(c, s)
        for k in range(trials):
            s.command("set_mode", mode="AUTO")
            s.command("load_program", program="line")
            c.run_until(lambda: c.kernel.machine.state == State.IDLE, 5.0)
            q0 = c.kernel.supervisor.q_cmd.copy()
            t0 = time.perf_counter()
            if s.command("run").ok:
                dt = _first_motion(c, q0, t0, 2.0)
                if dt is not None:
                    run.append(dt)
            c.run_until(lambda: c.kernel.machine.state != State.RUNNING, 10.0)
            faults += _recover(c, s)
            s.command("set_mode", mode="T1")
            s.command("enabling", state="enabled")
            s.command("jog", frame="joint", axis=1, direction=-1, mode="incremental", step=10.0)
            c.run_until(lambda: c.kernel.machine.state != State.JOGGING, 5.0)
            faults += _recover(c, s)
        stats = c.kernel.master.statistics()

    def summary(xs):
        if not xs:
            return {"n": 0}
        return {"median_ms": round(statistics.median(xs) * 1e3, 3), "max_ms": round(max(xs) * 1e3, 3), "n": len(xs)}

    return {"jog": summary(jog), "run": summary(run), "floor_period_ms": 4.0,
            "late_cycles": stats.late_cycles, "cycles": stats.cycles,
            "jitter_p99_ms": round(stats.jitter_p99 * 1e3, 3), "faults_from_load": faults,
            "load_average": round(os.getloadavg()[0], 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    args = parser.parse_args()
    robot = load_robot("sr4c")
    with tempfile.TemporaryDirectory() as tmp:
        programs = Path(tmp)
        (programs / "line.prg").write_text(LINE)
        lem = lemniscate(robot)
        peer = bus_only(robot, lem["cycles"])
        result = {
            "benchmark": "runtime",
            "lemniscate_lockstep": lem,
            "peer_bus_only_lockstep": peer,
            "runtime_share_of_cycle": round(1 - peer["wall_ms_per_cycle"] / lem["wall_ms_per_cycle"], 3),
            "latency_lockstep": latency_lockstep(robot, programs),
            "latency_realtime": latency_realtime(robot, programs, args.trials),
            "cpu_count": os.cpu_count(),
        }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
