"""The kernel's raw state: what every ``state`` event and every command's reply carries.

Taken in the kernel's thread between two cycles, as plain values (cheap to take and to
pickle); the service side renders it into the snapshot of docs/api.md
(:func:`controller.runtime.wire.snapshot.render_state`): no kinematics, unit conversion or
rounding of the pose in the cyclic task.
"""

from __future__ import annotations

import ntpath
import time


def _r(x: float, nd: int = 4) -> float:
    return round(float(x), nd)


#: Most instructions the snapshot's ``cycle_time.per_line`` lists (the slowest first beyond it).
MAX_PER_LINE = 200


def program_file(file: str) -> str:
    """A program file as the snapshot names it: relative to the programs folder. Programs are
    the folder's ``NAME.prg`` files (a program name has no folders, CALL finds its callee
    there), so that is the file's name; "" when unknown."""
    return ntpath.basename(file)     # both / and \\ separate folders


def cycle_time(c) -> dict:
    """``cycle_time`` of the snapshot for the loaded program: the last and best cycle [s] (best
    in the present mode), the cycle in progress, and per instruction (``file``, ``line``: a
    CALLed program's lines are filed under its own file) the seconds and runs of the cycle in
    progress (else the last one) next to the best cycle's; the loaded program's rows first, in
    line order, then each CALLed file's."""
    timer, name = c.cycles, c.supervisor.program_name
    out = {"last": None, "last_complete": None, "best": None, "running": None, "per_line": []}
    if not name:
        return out
    last, best = timer.last(name), timer.best(name, c.mode.value)
    current = timer.current()
    if current is not None and current.program != name.upper():
        current = None
    if last is not None:
        out["last"], out["last_complete"] = _r(last.seconds, 3), last.complete
    if best is not None:
        out["best"] = _r(best.seconds, 3)
    if current is not None:
        out["running"] = _r(current.seconds, 3)
    shown = current or last
    if shown is not None:
        rows = [i for i in shown.instructions if i.line > 0]
        if len(rows) > MAX_PER_LINE:
            rows = shown.slowest(MAX_PER_LINE)
        top = name.upper()
        files = {i.file: program_file(i.file) for i in rows}
        order = {f: (ntpath.splitext(n)[0].upper() != top, n) for f, n in files.items()}
        out["per_line"] = [{"file": files[i.file], "line": i.line, "seconds": _r(i.seconds, 3), "runs": i.runs,
                            "best": _r(best.time_of(i.file, i.line), 3) if best is not None else None}
                           for i in sorted(rows, key=lambda i: (order[i.file], i.line))]
    return out


def capture_state(c) -> dict:
    """The raw state of motion kernel ``c``, in its thread between cycles (see the module
    docstring)."""
    fb = c.feedback
    run = c.supervisor.run
    stats = c.master.statistics()
    payload = c.feedforward.payload
    return {
        "time": c.time,
        "q": fb.position.tolist(), "qd": fb.velocity.tolist(), "torque": fb.torque.tolist(),
        "following_error": fb.following_error.tolist(), "statusword": [int(s) for s in fb.statusword],
        "bus": (stats.load, stats.frames_per_s, int(stats.late_cycles), int(stats.cycles),
                stats.jitter_p99, int(stats.missing_tpdos)),
        "payload": (payload.mass, tuple(payload.cog)) if payload else None,
        "state": c.machine.state.value,
        "mode": c.mode.value,
        "override": c.override,
        "enabling": c.enabling.state.value,
        "estop": bool(c.estop_pressed),
        "program": c.supervisor.program_name,
        "line": int(run.line) if run is not None else 0,
        "program_state": c.supervisor.program_state,
        "waiting_for": run.waiting_for if run is not None else None,
        "inputs": list(c.io.inputs),
        "outputs": list(c.io.outputs),
        "alarms": c.alarms.snapshot(),
        "control": c.control_id,
        "message": c.supervisor.last_message,
        "enabling_reason": c.enabling_reason,
        "hold_reason": c.supervisor.hold_reason,
        "late_cycles": int(c.safety.late_cycles),
        "driven_inputs": list(c.io.driven_inputs),
        "cycle_time": cycle_time(c),
        "wall": time.time(),
        "boot": c.boot_id,
    }
