"""How long a killed own cabinet takes to be back and controllable (issue 26: within 10 s).

The real thing, ``--repeats`` times: the pendant (headless, 120x36) starts its own cabinet
(``controller serve``), takes control, loads a program and sets a payload; then the cabinet's
process is killed with SIGKILL, and the figures follow the restart phase by phase, as seconds
one after the other from the kill:

- ``detect``: the pendant's watcher sees the death and has started a new ``controller serve``
  (or handed the command line to its spare process, python and the imports done: ``spare``);
- ``listening``: from then until the new cabinet says it listens (its log), split by the
  cabinet's own boot figures (``controller serve: started in ...``): python and its imports, the
  kernel process (start and imports, drives boot and commissioning, kernel build) and the
  planner process beside it (they start together), the wait for the planner;
- ``reconnect``: from listening until the pendant has a new session (its reconnect);
- ``offer`` and ``control``: from the reconnect until the offer to restore the program and
  payload is shown, and until the pendant holds control of the new cabinet;
- ``total``: from the kill until both (back and controllable).

The peer, in the same run: a cold ``controller serve`` started by hand (no pendant, nothing
killed) until it listens, and its own boot figures: what the restart adds to a start is the
difference. And apart (beside the kernel's "drives boot and commissioning"): the boot and the
SDO configuration of the six emulated drives alone, realtime clock, in this process.

Prints one JSON object: per phase the best and the median over the repetitions, each
repetition's figures, and the load average and the CPU time stolen by the hypervisor (/proc/stat)
during the run: on a shared machine the figures move with them.

    python tests/benchmarks/bench_restart.py --repeats 3
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from pendant.app import PendantApp  # noqa: E402
from pendant.processes import start_cabinet  # noqa: E402
from pendant.screens.dialogs import ChoiceDialog  # noqa: E402
from timing import stolen_seconds  # noqa: E402

TARGET = 10.0  # s from the kill until back and controllable (issue 26)
BOOT_LINE = re.compile(r"controller serve: started in ([\d.]+) s: (.*)")
PHASE = re.compile(r"(.+?) (-?[\d.]+) s$")


def boot_figures(line: str) -> dict[str, float]:
    """The phases of ``controller serve: started in T s: name t s, ...`` (its log line)."""
    match = BOOT_LINE.search(line)
    if match is None:
        return {}
    out = {"cabinet started": float(match.group(1))}
    for part in match.group(2).split(", "):
        phase = PHASE.match(part.strip())
        if phase:
            out[phase.group(1)] = float(phase.group(2))
    return out


class CabinetWatch(threading.Thread):
    """Notes when the watcher has started a new cabinet (its pid changed) and when that one
    says it listens and how it booted (the log past ``offset``), polling every 2 ms."""

    def __init__(self, cabinet, first_pid: int, offset: int, killed: float) -> None:
        super().__init__(daemon=True)
        self.cabinet, self.first_pid, self.offset, self.killed = cabinet, first_pid, offset, killed
        self.marks: dict[str, float] = {}
        self.boot: dict[str, float] = {}

    def run(self) -> None:
        with open(self.cabinet.log_path, errors="replace") as log:
            log.seek(self.offset)
            text = ""
            while time.monotonic() - self.killed < 60:
                now = time.monotonic()
                if "spawned" not in self.marks and self.cabinet.process.pid != self.first_pid:
                    self.marks["spawned"] = now
                text += log.read()
                if "listening" not in self.marks and "controller serve: listening" in text:
                    self.marks["listening"] = now
                if BOOT_LINE.search(text):
                    self.boot = boot_figures(BOOT_LINE.search(text).group(0))
                    return
                time.sleep(0.002)


async def one_restart(app: PendantApp, pilot, cabinet) -> dict:
    """Kill the cabinet, follow it back; the phases [s] one after the other from the kill."""
    first = cabinet.process.pid
    spare = cabinet.spare_pid      # a spare process (its imports done) takes over when there is one
    offset = cabinet.log_path.stat().st_size
    os.kill(first, signal.SIGKILL)
    killed = time.monotonic()
    watch = CabinetWatch(cabinet, first, offset, killed)
    watch.start()
    seen: dict[str, float] = {}
    while time.monotonic() - killed < 60 and not ("offer" in seen and "control" in seen):
        now = time.monotonic()
        if "lost" not in seen and app.link != "connected":
            seen["lost"] = now
        if "lost" in seen and "reconnected" not in seen and app.link == "connected":
            seen["reconnected"] = now
        if "reconnected" in seen:
            if "offer" not in seen and isinstance(app.screen, ChoiceDialog):
                seen["offer"] = now
            if "control" not in seen and app.in_control and app.snapshot.connected:
                seen["control"] = now
        await pilot.pause(0.005)
    watch.join(timeout=5)
    if len(seen) < 4 or len(watch.marks) < 2:
        raise SystemExit(f"the cabinet did not come back within 60 s: pendant {seen}, cabinet {watch.marks}; see {cabinet.log_path}")
    spawned, listening = watch.marks["spawned"], watch.marks["listening"]
    boot = watch.boot
    phases = {"detect": spawned - killed, "listening": listening - spawned}
    taken_by_spare = spare is not None and cabinet.process.pid == spare
    if taken_by_spare:     # its age is not its boot: python and its imports were done before the kill
        boot = {k: v for k, v in boot.items() if k not in ("cabinet started", "python and imports")}
    phases.update({f"  {k}": v for k, v in boot.items()})
    phases.update({"reconnect": seen["reconnected"] - listening, "offer": seen["offer"] - seen["reconnected"],
                   "control": seen["control"] - seen["reconnected"],
                   "pendant saw the loss": seen["lost"] - killed,
                   "total": max(seen["offer"], seen["control"]) - killed})
    app.pop_screen()                      # leave the offer: the next kill starts from the same state
    return {"spare": taken_by_spare, **{k: round(v, 3) for k, v in phases.items()}}


async def restarts(repeats: int, programs: Path) -> list[dict]:
    cabinet, connection = start_cabinet(programs=str(programs), cell=["--no-cell"])
    app = PendantApp(connection)
    runs = []
    try:
        async with app.run_test(size=(120, 36)) as pilot:
            async def until(predicate, what: str) -> None:
                deadline = time.monotonic() + 60
                while not predicate():
                    if time.monotonic() > deadline:
                        raise SystemExit(f"timed out waiting for {what}")
                    await pilot.pause(0.02)

            await until(lambda: app.in_control and app.snapshot.connected and app.programs, "control")
            for _ in range(repeats):
                app.send("set_load", mass=4.0, cx=0.0, cy=0.0, cz=60.0)
                app.send("load_program", program="lemniscate")
                await until(lambda: app.snapshot.program == "lemniscate" and app.snapshot.payload is not None, "program and payload")
                runs.append(await one_restart(app, pilot, cabinet))
                await until(lambda: cabinet.spare_pid is not None, "the next spare")  # as after a restart
    finally:
        connection.close()
    return runs


def cold_start(programs: Path) -> dict:
    """A ``controller serve`` started by hand: seconds until it listens, and its boot figures."""
    with tempfile.NamedTemporaryFile("w+", suffix=".log") as log:
        began = time.monotonic()
        proc = subprocess.Popen([sys.executable, "-m", "controller", "serve", "--port", "0", "--no-cell",
                                 "--programs", str(programs)], stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, cwd=REPO)
        listening, text = None, ""
        try:
            while time.monotonic() - began < 60 and proc.poll() is None:
                text = Path(log.name).read_text(errors="replace")
                if listening is None and "controller serve: listening" in text:
                    listening = time.monotonic() - began
                if BOOT_LINE.search(text):
                    break
                time.sleep(0.002)
        finally:
            proc.terminate()
            proc.wait(timeout=20)
        if listening is None:
            raise SystemExit(f"controller serve did not start: {text[-2000:]}")
    return {"listening": round(listening, 3), **{f"  {k}": v for k, v in boot_figures(text).items()}}


def commissioning(repeats: int) -> dict:
    """Boot and SDO configuration of the six emulated drives alone (realtime clock) [s]."""
    from controller.bus import CanopenMaster
    from controller.cell.root import REALTIME_MASTER_OPTIONS
    from controller.drives import emulate_drives
    from controller.robot import load_robot

    robot = load_robot("sr4c")
    figures: dict[str, list[float]] = {"emulate drives": [], "boot": [], "configure": []}
    for i in range(repeats):
        with tempfile.TemporaryDirectory() as stored:
            channel = f"bench-restart-{os.getpid()}-{i}"
            t0 = time.perf_counter()
            plant = emulate_drives(robot, interface="virtual", channel=channel, parameter_dir=stored)
            t1 = time.perf_counter()
            master = CanopenMaster(robot, interface="virtual", channel=channel, clock="realtime",
                                   simulation=plant.simulation, restore_factory=True, **REALTIME_MASTER_OPTIONS)
            try:
                master.boot()
                t2 = time.perf_counter()
                master.configure()
                t3 = time.perf_counter()
            finally:
                master.shutdown()
                plant.shutdown()
        for name, value in zip(figures, (t1 - t0, t2 - t1, t3 - t2)):
            value = round(value, 3)
            figures[name].append(value)
    return {k: {"best": min(v), "median": statistics.median(v), "runs": v} for k, v in figures.items()}


def summary(runs: list[dict]) -> dict:
    """Per phase the best and the median over ``runs``."""
    return {k: {"best": min(r[k] for r in runs), "median": round(statistics.median(r[k] for r in runs), 3)}
            for k in runs[0] if all(k in r for r in runs)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="kills of the cabinet (default 3)")
    args = parser.parse_args()
    if not 1 <= args.repeats <= 20:
        raise SystemExit("--repeats: give 1 to 20")
    load_before, steal_before, t0 = os.getloadavg(), stolen_seconds(), time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        programs = Path(tmp) / "programs"
        programs.mkdir()
        for prg in (REPO / "programs").glob("*.prg"):
            shutil.copy(prg, programs / prg.name)
        runs = asyncio.run(restarts(args.repeats, programs))
        cold = [cold_start(programs) for _ in range(args.repeats)]
    sdo = commissioning(args.repeats)
    wall = time.monotonic() - t0
    steal = stolen_seconds() - steal_before
    phases, cold_phases = summary([{k: v for k, v in r.items() if k != "spare"} for r in runs]), summary(cold)
    print(json.dumps({
        "benchmark": "restart of a killed own cabinet (kill -9 -> back and controllable)",
        "target_s": TARGET,
        "met": phases["total"]["median"] <= TARGET,
        "phases_s": phases,
        "runs": runs,
        "peer_cold_serve_start_s": cold_phases,
        "drives_commissioning_alone_s": sdo,
        "load_average": {"before": [round(v, 2) for v in load_before], "after": [round(v, 2) for v in os.getloadavg()]},
        "steal_s": round(steal, 2), "steal_share": round(steal / (wall * (os.cpu_count() or 1)), 4),
        "cpus": os.cpu_count(),
    }, indent=1))


if __name__ == "__main__":
    main()
