"""The service side's load commands: load identification and the sensitivity map.

``identify_load`` plans the routine (:class:`~controller.identification.LoadIdentification`:
a slow joint move to the safe pose, the excitation of axes 3, 5 and 6, a settle) and hands it
to the kernel as an incremental jog, so that it moves exactly as a jog does: the mode's rules
and the enabling switch apply, ``jog_stop``, a hold or an E-stop stop it, safety watches every
cycle. The kernel's recorder keeps what the drives report each cycle. From the start until the
fit, collision supervision runs at :data:`IDENTIFY_SENSITIVITY` (the model does not know the
load yet: at 100 % an unknown payload's weight alone trips it, even at rest).
``load_identification`` fits the recording once the jog has ended (the least squares run here,
on the service side, never in the cyclic task) and, with ``apply``, makes the result the active
load (as ``set_load``). ``collision_map`` works out the sensitivity map
(:mod:`controller.robot.sensitivity`) at the present joints, here too.
"""

from __future__ import annotations

import numpy as np

from controller.errors import CommandError
from controller.identification import IdentificationError, LoadIdentification
from controller.robot.sensitivity import sensitivity_map
from controller.runtime.kernel.executor import rate_limits

#: [%] collision sensitivity from identify_load to its fit (assumed: three times the default
#: thresholds carry the weight of the arm class's 4 kg payload at 100 mm on every axis).
IDENTIFY_SENSITIVITY = 300.0
_TEXT = "load identification (axes 3, 5, 6 in the safe pose)"


class LoadDesk:
    """Load identification and the sensitivity map for one cabinet."""

    def __init__(self, cabinet):
        self.cabinet = cabinet
        #: The identification under way (``identify_load``), until ``load_identification``
        self.identification: LoadIdentification | None = None

    def _supervised(self, command: str) -> dict:
        info = self.cabinet.kernel_call("collision_sensitivity")
        if not info["supervised"]:
            raise CommandError(f"{command}: this cell runs the inertia-only plant, whose torques know no "
                               "arm and no payload; start it with --plant dynamics")
        return info

    def collision_map(self, session) -> dict:
        """The map at the joints of the present state, with the kernel's thresholds of the last
        cycle (the dynamic part included: "now") and its active tool."""
        c = self.cabinet
        info = self._supervised("collision_map")
        q = np.radians(np.asarray(c.snapshot()["joints"], dtype=float))
        out = sensitivity_map(c.robot, q, np.asarray(info["limits_nm"]), np.asarray(info["tool"])).as_dict()
        out["in_force"] = info["in_force"]
        return out

    def identify_load(self, session, duration: float) -> dict:
        c = self.cabinet
        self._supervised("identify_load")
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
        self.identification = run
        return {"seconds": round(float(t[-1]), 3), "pose": np.degrees(run.path.pose).round(3).tolist(),
                "axes": list(run.path.axes)}

    def load_identification(self, session, apply: bool) -> dict:
        c = self.cabinet
        run = self.identification
        if run is None:
            raise CommandError("load_identification: no identification has run; send identify_load first")
        if c.kernel_state() == "jogging":
            raise CommandError("load_identification: the identification is still moving; ask again when it stands")
        c.kernel_call("recording", {"start": False})
        c.kernel_call("end_jog_section", {})
        arrays = c.kernel_call("recording")["arrays"]
        moving = np.flatnonzero(arrays["state"] == "jogging")
        for k, i in enumerate(moving[: len(run)]):
            run.take(k, arrays["position"][i], arrays["torque"][i])
        self.identification = None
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
