"""Load identification through the cabinet's API: ``identify_load`` and ``load_identification``.

``identify_load`` plans the routine (:class:`~controller.identification.LoadIdentification`:
a slow joint move to the safe pose, the excitation of axes 3, 5 and 6, a settle) and hands it
to the kernel as an incremental jog, so that it moves exactly as a jog does: the mode's rules
and the enabling switch apply, ``jog_stop``, a hold or an E-stop stop it, safety watches every
cycle. The kernel's recorder keeps what the drives report each cycle. From the start until the
fit, collision supervision runs at :data:`IDENTIFY_SENSITIVITY` (the model does not know the
load yet: at 100 % an unknown payload's weight alone trips it, even at rest). ``load_identification`` fits the recording once
the jog has ended (the least squares run here, on the service side, never in the cyclic task)
and, with ``apply``, makes the result the active load (as ``set_load``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from controller.errors import CommandError
from controller.identification import IdentificationError, LoadIdentification
from controller.runtime.kernel.executor import rate_limits
from controller.runtime.service.cabinet_commands import handler

if TYPE_CHECKING:
    from controller.runtime.service.cabinet import VirtualController

#: [%] collision sensitivity while the identification moves (assumed: three times the default
#: thresholds carry the weight of the arm class's 4 kg payload at 100 mm on every axis).
IDENTIFY_SENSITIVITY = 300.0
_TEXT = "load identification (axes 3, 5, 6 in the safe pose)"


@handler
def cmd_identify_load(c: "VirtualController", session, duration: float) -> dict:
    info = c.kernel_call("collision_sensitivity")
    if not info["supervised"]:
        raise CommandError("identify_load: this cell runs the inertia-only plant, whose torques know no "
                           "payload; start it with --plant dynamics")
    start = c.kernel_call("jog_prepare", {})
    if start["reduced"]:
        raise CommandError("identify_load: the excitation moves faster than T1's reduced speed allows; "
                           "switch to T2 (set_mode) and hold the enabling switch")
    q_start = np.asarray(start["q"], dtype=float)
    try:
        run = LoadIdentification(c.robot, c.period, q_start, duration=duration)
    except ValueError as exc:
        raise CommandError(f"identify_load: {exc}") from None
    q = np.vstack([q_start[None, :], run.setpoints])      # cycle k sends setpoints[k]
    t = np.arange(len(q)) * c.period
    rate, accel = rate_limits(np.gradient(q, c.period, axis=0), c.robot.limits.acceleration, c.robot.limits.jerk)
    c.kernel_call("recording", {"start": True})
    c.kernel_call("jog_path", {"q_start": q_start, "t": t, "q": q, "rate": rate, "accel": accel,
                               "text": _TEXT, "supervision": [IDENTIFY_SENSITIVITY] * 6})
    c.identification = run
    return {"seconds": round(float(t[-1]), 3), "pose": np.degrees(run.path.pose).round(3).tolist(),
            "axes": list(run.path.axes)}


@handler
def cmd_load_identification(c: "VirtualController", session, apply: bool) -> dict:
    run = getattr(c, "identification", None)
    if run is None:
        raise CommandError("load_identification: no identification has run; send identify_load first")
    if c.kernel_state() == "jogging":
        raise CommandError("load_identification: the identification is still moving; ask again when it stands")
    c.kernel_call("recording", {"start": False})
    c.kernel_call("end_jog_section", {})
    arrays = c.kernel_call("recording")["arrays"]
    moving = np.flatnonzero(arrays["state"] == "jogging")
    rows = moving[: len(run)] if len(moving) else moving
    for k, i in enumerate(rows):
        run.take(k, arrays["position"][i], arrays["torque"][i])
    c.identification = None
    try:
        estimate = run.result()
    except IdentificationError as exc:
        raise CommandError(f"load_identification: {exc}") from None
    out = estimate.as_dict()
    if apply:
        mass, cog = out["mass"], out["cog_mm"]
        c.kernel_call("set_load", {"mass": max(mass, 0.0), "cx": cog[0], "cy": cog[1], "cz": cog[2]})
    out["applied"] = bool(apply)
    return out
