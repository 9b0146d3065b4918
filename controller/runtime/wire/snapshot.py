"""The ``state`` snapshot (docs/api.md): the one place where the cabinet's SI values become the
units people see (mm, degrees, mm/s, deg/s, %).

The kernel captures its raw state (:func:`~controller.runtime.kernel.state_capture.capture_state`,
plain values, in its thread); :func:`render_state` renders it on the service side, so the
kinematics, unit conversions and rounding never run in the cyclic task."""

from __future__ import annotations

import functools
import math

import numpy as np

from controller.fieldbus import cia402 as sm
from controller.motion.rotations import matrix_to_pose

_DEG = 180.0 / math.pi


def _r(x: float, nd: int = 4) -> float:
    return round(float(x), nd)


#: The drives' EMCY code of a holding brake that does not hold (controller.drives.drive_set).
BRAKE_FAULT = "0xFF10"


def brake_states(brake_open, drive_states, alarms: list[dict]) -> list[str]:
    """Per axis the holding brake as the drives report it (statusword bit 14, ``brake_open``):
    ``"fault"`` while the axis has an active brake-fault alarm (EMCY 0xFF10), ``"open"``,
    ``"releasing"`` (the drive is enabled, its brake not open yet), else ``"closed"``."""
    faulty = {a.get("axis") for a in alarms if a.get("code") == BRAKE_FAULT and a.get("active")}
    out = []
    for i, released in enumerate(brake_open):
        if i + 1 in faulty:
            out.append("fault")
        elif released:
            out.append("open")
        elif drive_states[i] == "OPERATION ENABLED":
            out.append("releasing")
        else:
            out.append("closed")
    return out


@functools.lru_cache(maxsize=16)
def _pose_at(robot, tool: bytes, q: tuple[float, ...]) -> tuple[float, ...]:
    """The TCP pose (x, y, z [m], roll, pitch, yaw [rad]) at joints ``q`` [rad] with the robot's
    ``tool`` (its flange2tcp, as bytes: part of the key): an arm at rest is rendered twenty
    times a second at the same joints, worked out once."""
    return tuple(matrix_to_pose(robot.fk(np.asarray(q, dtype=float))).tolist())


def render_state(raw: dict, robot) -> dict:
    """The ``state`` snapshot (docs/api.md) from the kernel's raw state ``raw`` and the robot
    model: the pose and TCP speed, per-drive rows, and every value in the units people see."""
    q = np.asarray(raw["q"], dtype=float)
    qd = np.asarray(raw["qd"], dtype=float)
    pose = _pose_at(robot, robot.flange2tcp.tobytes(), tuple(raw["q"]))
    v_tcp = (robot.jacobian(q) @ qd)[:3] if qd.any() else qd[:3]   # at rest: no Jacobian needed
    rated = [j.drive.rated_torque for j in robot.joints]
    alarms = raw["alarms"]
    statuswords = raw["statusword"]
    drive_states = [sm.decode_state(s) for s in statuswords]
    brakes = brake_states([bool(s & sm.SW_BRAKE_OPEN) for s in statuswords], drive_states, alarms)
    drives = [{"axis": i + 1, "state": drive_states[i].replace(" ", "_"), "statusword": statuswords[i],
               "following_error": _r(raw["following_error"][i] * _DEG, 5),
               "torque": _r(raw["torque"][i] / rated[i] * 100.0, 2),   # = 0x6077 / 10: % of rated
               "brake": brakes[i]}
              for i in range(len(q))]
    load, frames_per_s, late, cycles, jitter_p99, missing = raw["bus"]
    payload = raw["payload"]
    return {
        "time": _r(raw["time"], 4),
        "state": raw["state"],
        "mode": raw["mode"],
        "override": _r(raw["override"] * 100.0, 2),
        "servo": all(state == sm.OPERATION_ENABLED for state in drive_states),
        "enabling": raw["enabling"],
        "estop": raw["estop"],
        "program": raw["program"],
        "line": raw["line"],
        "program_state": raw["program_state"],
        "waiting_for": raw["waiting_for"],
        "joints": [_r(v * _DEG) for v in q],
        "joint_velocities": [_r(v * _DEG) for v in qd],
        "pose": [_r(v * 1e3) for v in pose[:3]] + [_r(v * _DEG) for v in pose[3:]],
        "tcp_speed": _r(float(np.linalg.norm(v_tcp)) * 1e3, 3),
        "inputs": raw["inputs"],
        "outputs": raw["outputs"],
        "alarms": alarms,
        "drives": drives,
        "payload": None if payload is None else {"mass": _r(payload[0], 3),
                                                 "cog": [_r(v * 1e3, 2) for v in payload[1]]},
        "bus": {"load": _r(load, 4), "frames_per_s": _r(frames_per_s, 1), "late_cycles": late, "cycles": cycles,
                "jitter_p99_ms": _r(jitter_p99 * 1e3, 3), "missing_tpdos": missing},
        "control": raw["control"],
        "message": raw["message"],
        "enabling_reason": raw["enabling_reason"],
        "hold_reason": raw["hold_reason"],
        "late_cycles": raw["late_cycles"],
        "driven_inputs": raw["driven_inputs"],
        "cycle_time": raw["cycle_time"],
        "wall": raw["wall"],
        "boot": raw["boot"],
    }
