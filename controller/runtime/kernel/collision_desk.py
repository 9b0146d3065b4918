"""The kernel's collision commands: supervision's sensitivity and what it reads, an obstacle.

Methods bound from the command table (owner ``collision``), run between two cycles in the
kernel's thread: ``set_collision_sensitivity`` (the cabinet's setting per axis),
``collision_sensitivity`` (the settings in force, each axis's threshold, the active tool: what
the sensitivity map needs), ``set_collision_retract`` (the opt-in retract after a collision
stop, :mod:`~controller.runtime.kernel.retract`), ``end_jog_section`` (load identification's
raised supervision ends) and the collision half of ``inject_fault`` (at the active tool's tip).
"""

from __future__ import annotations

import numpy as np

from controller.errors import CommandError
from controller.runtime.kernel.retract import CollisionRetract, check_distance


class CollisionDesk:
    """Collision supervision's commands for one kernel (a MotionKernel: its ``robot``,
    ``collision`` monitor, ``cell``, ``log``), the active tool and the sections in force."""

    def __init__(self, kernel):
        self.kernel = kernel
        #: The flange2tcp (4, 4) the arm works with: the running program's TOOL (the last one
        #: after it), else the robot file's; where an injected obstacle meets the arm
        self.active_tool = np.array(kernel.robot.flange2tcp, dtype=float)
        #: A jog's collision sensitivities (load identification, until its fit), None: none
        self.jog_section: tuple | None = None
        self._section = None
        #: The retract after a collision stop (its distance: the cabinet's, a section's)
        self.retract = CollisionRetract(kernel)

    def follow(self, segment, run) -> None:
        """Each cycle: the program segment being executed (or None) brings its TOOL and its
        SUPERVISION; else load identification's raised setting holds until its fit; the
        program's setting ends with the run."""
        if segment is not None:
            tool = segment.tool
            if tool is not None:
                self.active_tool = tool
            self._use(segment.supervision)
            self.retract.section = segment.step.retract
            self.jog_section = None
        elif self.jog_section is not None:
            self._use(self.jog_section)
        elif run is None or run.state.ended:
            self._use(None)
            self.retract.section = None

    def _use(self, percent) -> None:
        """A section's collision sensitivities (None: the cabinet's), when they change."""
        col = self.kernel.collision
        if col is not None and percent is not self._section:
            self._section = percent
            col.set_section(percent)

    def info(self) -> dict:
        """The settings [%] (the cabinet's, the section's, the ones in force), each axis's static
        threshold and its whole one in the last cycle (the dynamic part included) [N m], and the
        active tool (flange2tcp, (4, 4))."""
        k = self.kernel
        col = k.collision
        if col is None:
            return {"supervised": False, "tool": self.active_tool.tolist()}
        r = self.retract
        return {"supervised": True, "cabinet": col.base.tolist(),
                "retract_mm": {"cabinet": r.base * 1e3, "section": None if r.section is None else r.section * 1e3,
                               "in_force": r.distance * 1e3, "last": r.last_mm},
                "section": None if col.section is None else col.section.tolist(),
                "in_force": col.sensitivity.tolist(), "thresholds_nm": [round(float(t), 4) for t in col.thresholds],
                "limits_nm": [round(float(t), 4) for t in col.limit], "tool": self.active_tool.tolist()}

    def collision_sensitivity(self) -> dict:
        return self.info()

    def set_collision_sensitivity(self, percent) -> dict:
        k = self.kernel
        if k.collision is None:
            raise CommandError("set_collision_sensitivity: this cell runs the inertia-only plant: no gravity, "
                               "friction or payload to compare the torques with, so no collision supervision; "
                               "start it with --plant dynamics")
        values = percent if isinstance(percent, list) else [percent]
        if len(values) not in (1, 6):
            raise CommandError(f"set_collision_sensitivity: give one percentage for every axis or six, got {len(values)}")
        try:
            k.collision.set_sensitivity(values)
        except (TypeError, ValueError) as exc:
            raise CommandError(f"set_collision_sensitivity: {exc}") from None
        k.log("collision sensitivity: " + ", ".join(f"{n} {v:g} %" for n, v in zip(k.robot.joint_names, k.collision.base)))
        return self.info()

    def set_collision_retract(self, on: bool, distance_mm: float = 5.0) -> dict:
        """The cabinet's retract after a collision stop: ``on`` with ``distance_mm`` back along
        the path, or off (a program's ``SUPERVISION ... RETRACT=`` overrides it in its section)."""
        k = self.kernel
        if k.collision is None:
            raise CommandError("set_collision_retract: this cell runs the inertia-only plant: no collision "
                               "supervision, so no collision stop to retract after; start it with --plant dynamics")
        try:
            self.retract.base = check_distance(distance_mm) if on else 0.0
        except ValueError as exc:
            raise CommandError(f"set_collision_retract: {exc}") from None
        k.log(f"collision retract: {self.retract.base * 1e3:g} mm" if on else "collision retract: off")
        return self.info()

    def retracts(self, verdict) -> bool:
        """A fault stop begins (the safety monitor's ``verdict``): True when a retract follows
        it (a collision's, with a retract in force), then the stop holds the drives enabled."""
        return verdict.collision and self.retract.engage(self.active_tool)

    def end_jog_section(self) -> dict:
        """The jog's collision sensitivities end (load identification: the load is known now)."""
        self.jog_section = None
        return {}

    def inject_collision(self, force: float, direction) -> dict:
        """An obstacle from the next cycle at the active tool's tip: ``force`` [N] along
        ``direction`` (world axes; None: against the TCP's motion)."""
        k = self.kernel
        tip = self.active_tool[:3, 3]
        try:
            k.cell.faults.collide(tip.tolist(), force, direction)
        except (TypeError, ValueError) as exc:
            raise CommandError(f"inject_fault: {exc}") from None
        k.log(f"fault injected: a {force:g} N collision at the active tool's tip "
              f"({', '.join(f'{1e3 * c:.1f}' for c in tip)}) mm on the flange")
        return {}
