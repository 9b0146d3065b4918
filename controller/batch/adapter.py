"""The one place the batch uses the cabinet (controller.runtime, and the drives' plant names):
one job's lockstep run.

A job runs exactly as ``controller run`` runs a program: a lockstep
:class:`~controller.runtime.VirtualController` on the job's files, the program run end to end by
:func:`~controller.runtime.service.run_to_end.run_to_end` (servo on, AUTO, override, load, run), the summary
from its recorder. What the batch adds is in the cabinet's API, before the run: the payload
variant is the cabinet's active load (``set_load``, what moves without a program ``LOAD`` carry),
and the same load is on the emulated arm's flange (felt by the dynamics plant). The plant is
``--plant``'s, else the cell file's ``plant:``, else the cabinet's default, as ``controller run``. The run writes its
candump bus log into the job's folder; its digest (:func:`bus_log_digest`) is the job's.
"""

from __future__ import annotations

import hashlib
import heapq
import tempfile
import time
from pathlib import Path

import numpy as np

from controller.batch.jobs import Job
from controller.batch.results import JobResult
from controller.errors import ControllerError
from controller.robot.dynamics import Payload


def plants() -> tuple[str, ...]:
    """The emulated drives' plants (the cabinet's ``plant=``)."""
    from controller.cell import PLANTS

    return tuple(PLANTS)


def check_cell_file(path: str | Path) -> None:
    """Raise the cell file's first error (``file:line: ...``) before any job starts."""
    from controller.runtime.kernel.peripherals import load_cell_file

    load_cell_file(path)


def _payload(load) -> Payload:
    mass, *cog = load
    return Payload.of(mass, np.asarray(cog, dtype=float) * 1e-3)


def _set_load(cabinet, load) -> None:
    """The cabinet's active load: the kernel's ``set_load`` command (as the API's), sent the way
    run_to_end reads the recorder, so no session comes and goes (which would raise an alarm)."""
    mass, cx, cy, cz = load
    cabinet.kernel_call("set_load", {"mass": mass, "cx": cx, "cy": cy, "cz": cz})


def _torque_share(robot, trajectories, load) -> list[float]:
    """Peak planned torque per joint [% of its peak torque] over every planned segment, with the
    job's payload (the planner's own torque check, :func:`controller.planner.torque.torque_peaks`)."""
    from controller.planner.torque import TorqueCheck, torque_peaks

    if not trajectories:
        return [0.0] * 6
    check = TorqueCheck(robot)
    payload = _payload(load) if load is not None else None
    moves = [max(len(t.sources), int(t.move.max()) + 1 if len(t.move) else 0) for t in trajectories]
    peaks = [torque_peaks(robot, t, [payload] * m, check).overall for t, m in zip(trajectories, moves)]
    return [round(100.0 * float(v), 3) for v in np.max(peaks, axis=0)]


def _plain(value):
    """JSON-safe copies of numpy scalars and arrays inside ``value``."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


#: Lines a bus log's frames may be out of time order in its file (see :func:`bus_log_digest`).
REORDER_WINDOW = 4096


def _stamp(line: bytes) -> float:
    """The time stamp of a candump line ``(0.003501) can0 581#... R`` [s] (inf if none)."""
    try:
        return float(line[1:line.index(b")")]) if line.startswith(b"(") else float("inf")
    except ValueError:
        return float("inf")


def bus_log_digest(path: str | Path) -> str | None:
    """sha256 (hex) of a candump bus log's lines in time order (None: no log).

    The frames of a lockstep run and their bus-time stamps are deterministic, but the writer is
    fed from more than one thread during the start-up SDO exchange (a request and its answer),
    so two such lines may stand swapped in the file (seen: once in a dozen runs on a loaded
    machine). Hashing the lines ordered by (time stamp, text), through a bounded reordering
    window, gives the same digest for the same frames, in constant memory.
    """
    path = Path(path)
    if not path.is_file():
        return None
    digest = hashlib.sha256()
    window: list[tuple[float, bytes]] = []
    with path.open("rb") as f:
        for line in f:
            heapq.heappush(window, (_stamp(line), line))
            if len(window) > REORDER_WINDOW:
                digest.update(heapq.heappop(window)[1])
    while window:
        digest.update(heapq.heappop(window)[1])
    return digest.hexdigest()


def run_job(job: Job, key: str = "") -> JobResult:
    """Run ``job`` in this process; a program error is a ``failed`` result naming
    ``file:line:col``. Anything else raised is a bug or a machine failure (the caller retries)."""
    from controller.runtime import VirtualController
    from controller.runtime.service.cabinet_cli import holding_torque
    from controller.runtime.service.run_to_end import run_to_end

    s, b = job.settings, job.bundle
    base = {"job": job.name, "program": job.program, "variant": _plain(job.variant), "key": key}
    wall0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="robot-cell-job-") as tmp:
        root = Path(tmp)
        folder, cell, robot = b.write(root)
        bus_log = root / "bus.log"
        # the payload is on the emulated flange too (the dynamics plant feels it; inertia ignores it)
        options = {"payload": _payload(s.load)} if s.load is not None else {}
        try:
            with VirtualController(robot=str(robot), programs_dir=folder, clock="lockstep", period=s.period,
                                   bus_log=bus_log, cell_file=cell, plant=s.plant,
                                   drive_options=options) as cabinet:
                if s.load is not None:
                    _set_load(cabinet, s.load)
                summary, _ = run_to_end(cabinet, b.program, override=s.override, timeout=s.timeout)
                rest = holding_torque(cabinet)     # as controller run: the arm settles, then reports
                per_line = cabinet.snapshot().get("cycle_time", {}).get("per_line", [])
                torque = _torque_share(cabinet.robot, cabinet.trajectories, s.load)
        except ControllerError as exc:
            return JobResult(**base, outcome="failed", result="error", message=b.map_message(str(exc), root),
                             bus_log_sha256=bus_log_digest(bus_log), wall_time=time.perf_counter() - wall0)
        digest = bus_log_digest(bus_log)
    alarms = [{**_plain(a), "text": b.map_message(str(a.get("text", "")), root)} for a in summary.alarms]
    faults = [a for a in alarms if a.get("severity") == "fault"]
    done = summary.result == "done" and not faults
    message = b.map_message(summary.message, root)
    if not done and not message:
        message = (f"the program did not end cleanly ({summary.result})"
                   + (f": {faults[0]['code']} {faults[0]['text']}" if faults else ""))
    program_file = str(Path(b.folder) / f"{b.program}.prg")
    # each row's file (a CALLed program's own), named in the folder as the user named it
    files = {r.get("file") or "": str(Path(b.folder) / r["file"]) if r.get("file") else program_file
             for r in per_line}
    return JobResult(
        **base, outcome="done" if done else "failed", result=summary.result, message=message,
        cycle_time=round(float(summary.cycle_time), 6), cycles=int(summary.cycles),
        instructions=[{"file": files[r.get("file") or ""], "line": int(r["line"]), "seconds": float(r["seconds"]),
                       "runs": int(r["runs"])} for r in per_line],
        max_deviation=round(float(summary.max_deviation) * 1e3, 6),
        end_error=round(float(summary.end_error) * 1e3, 6), torque_share=torque,
        following_error=[round(float(v), 6) for v in np.degrees(summary.max_following_error)],
        alarms=alarms, holding_torque=rest, bus_log_sha256=digest, wall_time=time.perf_counter() - wall0)
