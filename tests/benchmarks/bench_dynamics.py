"""Benchmark of the rigid-body plant: lockstep speed next to the inertia-only plant, and the
lemniscate with a 4 kg payload with and without torque feed-forward.

Prints one JSON object:

- ``lockstep_cycles_per_s``: full lockstep cycles (6 RPDOs, SYNC, 12 TPDOs, six CiA 402 drives,
  master decoding) per wall-clock second for ``inertia`` (each axis a lone inertia: the peer,
  measured in the same run), ``dynamics`` (the arm's rigid-body dynamics with a 4 kg payload,
  friction and brakes) and ``dynamics_feedforward`` (the same plus the controller's model
  torque of every setpoint sent as 0x60B2); target >= 2000 for six drives, dynamics on;
  ``..._cpu_us_per_cycle`` the CPU time per cycle;
- ``lemniscate_4kg``: ``programs/lemniscate.prg`` with ``LOAD(4, 0, 0, 60)`` run end to end by
  the cabinet (lockstep) on the dynamics plant carrying that payload (the same load also given
  with ``set_load`` before the run, as an operator declares the tool's load), with and without the
  torque feed-forward: the path deviation [mm] (geometric, TCP of the drives' feedback to the
  planned path), the largest following error per axis [deg], the largest torque residual level
  of collision supervision (1.0 = its threshold), and the result; ``following_error_ratio``:
  per axis, the largest following error without the feed-forward over the one with it;
- ``lemniscate_4kg_breakdown``: the same run's setpoints replayed on the plant alone
  (``RigidBodyBank``, no bus), for the drives as tuned on the arm (``arm``: 100 % velocity
  feed-forward, 50 Hz / 40 /s) and as the robot file gives them (``robot_file``: 80 %, 100-150 Hz /
  126-188 /s): the largest following error with and without the torque feed-forward [deg] and
  its kinematic lag part ``(1 - k_ff) v / Kp`` [deg], what no torque feed-forward can remove.

Usage: ``python tests/benchmarks/bench_dynamics.py [--cycles 4000] [--no-lemniscate]``
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import HostShare  # this folder is on sys.path when a script runs

from controller.bus import CanopenMaster
from controller.drives import emulate_drives
from controller.drives.axis import AxisParameters
from controller.drives.plant import RigidBodyBank
from controller.robot import load_robot
from controller.robot.dynamics import Payload
from controller.robot.feedforward import SetpointTorque

ROOT = Path(__file__).resolve().parents[2]
PAYLOAD = Payload.of(4.0, (0.0, 0.0, 0.06))


def trajectory(q0: np.ndarray, n: int, period: float) -> np.ndarray:
    t = np.arange(1, n + 1)[:, None] * period
    return q0 + np.radians([30, -20, 25, 40, 30, 60]) * np.sin(2 * np.pi * t / 2.0)


def bench_lockstep(robot, cycles: int, plant: str, feedforward: bool) -> dict:
    channel = f"bench-dyn-{plant}-{feedforward}-{os.getpid()}"
    options = {"plant": plant, "payload": PAYLOAD} if plant == "dynamics" else {}
    with emulate_drives(robot, channel=channel, **options) as drives:
        with CanopenMaster(robot, simulation=drives.simulation, channel=channel) as master:
            master.start()
            model = SetpointTorque(robot, master.period, PAYLOAD)
            q0 = master.feedback.position.copy()
            model.reset(q0)
            for _ in range(50):                  # the holding brakes open (0.1 s)
                master.cycle(q0, model.torque(q0) if feedforward else None)
            targets = trajectory(q0, cycles, master.period)
            warm = 200
            for q in targets[:warm]:
                master.cycle(q, model.torque(q) if feedforward else None)
            cpu, wall = time.process_time(), time.perf_counter()
            worst = np.zeros(6)
            for q in targets[warm:]:
                fb = master.cycle(q, model.torque(q) if feedforward else None)
                worst = np.maximum(worst, np.abs(fb.following_error))
            wall = time.perf_counter() - wall
            cpu = time.process_time() - cpu
            n = cycles - warm
            return {"cycles_per_s": round(n / wall, 1), "cpu_us_per_cycle": round(cpu / n * 1e6, 1),
                    "cycles_per_cpu_s": round(n / cpu, 1),   # what a core of its own would give
                    "all_enabled_at_end": fb.enabled,
                    "max_following_error_deg": [round(float(v), 4) for v in np.degrees(worst)]}


def bench_lemniscate(feedforward: bool) -> dict:
    from controller.runtime import VirtualController
    from controller.runtime.service.run_to_end import run_to_end

    folder = Path(tempfile.mkdtemp(prefix="bench-dyn-"))
    text = (ROOT / "programs" / "lemniscate.prg").read_text(encoding="utf-8")
    lines = text.split("\n")
    at = next(i for i, line in enumerate(lines) if line.upper().startswith("PROGRAM "))
    lines.insert(at + 1, "  LOAD(4, 0, 0, 60)")
    (folder / "lemniscate.prg").write_text("\n".join(lines), encoding="utf-8")
    cabinet = VirtualController(clock="lockstep", programs_dir=folder,
                                channel=f"bench-dyn-lem-{feedforward}-{os.getpid()}",
                                drive_options={"plant": "dynamics", "payload": PAYLOAD})
    try:
        kernel = cabinet.port.kernel
        kernel.send_feedforward = feedforward
        kernel.handle("set_load", {"mass": 4.0, "cx": 0.0, "cy": 0.0, "cz": 60.0})   # the declared tool load
        summary, _ = run_to_end(cabinet, "lemniscate", timeout=600)
        rec = kernel.observation.recorder.arrays()
        setpoints = rec["target"][np.isin(rec["state"], ["running"])]
        return {"setpoints": setpoints, "result": summary.result, "message": summary.message,
                "path_deviation_mm": round(summary.max_deviation * 1e3, 4),
                "end_error_mm": round(summary.end_error * 1e3, 4),
                "max_following_error_deg": [round(float(v), 4) for v in np.degrees(summary.max_following_error)],
                "collision_level_peak": [round(float(v), 3) for v in kernel.collision.peak_level],
                "cycles": summary.cycles}
    finally:
        cabinet.shutdown()


def breakdown(robot, setpoints: np.ndarray, period: float) -> dict:
    """Replay ``setpoints`` (N, 6) [rad] on the plant alone for both tunings (see the docstring)."""
    params = [AxisParameters.of_joint(j) for j in robot.joints]
    out = {}
    for name, arm in (("arm", True), ("robot_file", False)):
        row = {}
        for feedforward in (True, False):
            bank = RigidBodyBank.of_robot(robot, params, period, PAYLOAD, arm_tuning=arm)
            bank.reset(setpoints[0])
            model = SetpointTorque(robot, period, PAYLOAD)
            model.reset(setpoints[0])
            on = np.ones(6, dtype=bool)
            worst = np.zeros(6)
            for q in np.vstack([np.repeat(setpoints[:1], 50, axis=0), setpoints]):
                tau = model.torque(q)
                bank.offset = tau if feedforward else np.zeros(6)
                bank.step(q, on)
                worst = np.maximum(worst, np.abs(q - bank.q))
            row["with_feedforward_deg" if feedforward else "without_feedforward_deg"] = \
                [round(float(v), 4) for v in np.degrees(worst)]
        v = np.abs(np.diff(setpoints, axis=0)).max(axis=0) / period
        lag = (1.0 - bank.kff) * v / bank.kp
        row["lag_part_deg"] = [round(float(x), 4) for x in np.degrees(lag)]
        row["tuning"] = {"velocity_feedforward": [float(x) for x in bank.kff],
                         "velocity_bandwidth_hz": [round(float(x) / (2 * np.pi), 1) for x in bank.wv],
                         "position_gain_per_s": [round(float(x), 1) for x in bank.kp]}
        out[name] = row
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=4000)
    parser.add_argument("--no-lemniscate", action="store_true")
    args = parser.parse_args()
    robot = load_robot("sr4c")
    host = HostShare()
    out: dict = {"lockstep": {
        "inertia": bench_lockstep(robot, args.cycles, "inertia", False),
        "dynamics": bench_lockstep(robot, args.cycles, "dynamics", False),
        "dynamics_feedforward": bench_lockstep(robot, args.cycles, "dynamics", True),
    }}
    out["lockstep_cycles_per_s"] = {k: v["cycles_per_s"] for k, v in out["lockstep"].items()}
    out["target_cycles_per_s"] = 2000
    if not args.no_lemniscate:
        with_ff, without = bench_lemniscate(True), bench_lemniscate(False)
        setpoints = with_ff.pop("setpoints")
        without.pop("setpoints")
        ratio = np.array(without["max_following_error_deg"]) / np.array(with_ff["max_following_error_deg"])
        out["lemniscate_4kg"] = {"with_feedforward": with_ff, "without_feedforward": without,
                                 "following_error_ratio": [round(float(r), 2) for r in ratio]}
        out["lemniscate_4kg_breakdown"] = breakdown(robot, setpoints, 0.004)
    out.update(host.figures())    # a wall-clock figure: trust it on a quiet host only
    print(json.dumps(out))


if __name__ == "__main__":
    main()
