"""Motion instructions made planner requests: targets, options and SPEED in SI units.

A mixin of the interpreter (:class:`controller.language.interpreter.Interpreter`): a MOVJ,
MOVL, MOVC or MOVS becomes a ``MoveJ/MoveL/MoveC/MoveS`` in world coordinates, the program's
FRAME applied and its TOOL attached, SPEED folded into the speeds, computed options (V=, VJ=,
Z=, ACC=) checked against their ranges, and Cartesian targets (an ``OFFS`` included) checked
for reach with the configuration asked for. Kept apart from control flow because it is where
the program meets the robot (kinematics, workspace), with its own errors. The mixin reads
``robot``, ``_reach``, ``tool``, ``world2frame`` and ``speed_scale``.
"""

from __future__ import annotations

import numpy as np

from controller.language import nodes as n
from controller.language.evaluation import CallFrame
from controller.language.points import cart_to_matrix
from controller.language.units import to_si
from controller.planner.requests import (FINE, CartesianTarget, JointTarget, MoveC, MoveJ, MoveL,
                                         MoveS, SourceRef, Zone)


class MotionRequests:
    """Planner requests from motion instructions (see the module docstring)."""

    def _request(self, m: n.Move, frame: CallFrame):
        opts = {o.key: o for o in m.options}
        source = SourceRef(frame.program.file, m.line, m.column,
                           self._line_text(frame.program, m.line).split(";")[0].strip())
        top = self.robot.description.max_tcp_speed
        common = {"source": source, "tool": self.tool, "zone": FINE}
        if "Z" in opts:
            common["zone"] = Zone(self._option(opts["Z"], frame, 0.0, 0.5, "Z=", "mm"))
        if "ACC" in opts:
            common["acceleration"] = self._option(opts["ACC"], frame, 0.0, 1.0, "ACC=", "%")
        targets = [self._target(t, frame, joint_ok=(m.kind == "MOVJ")) for t in m.targets]
        if m.kind == "MOVJ":
            vj = self._option(opts["VJ"], frame, 0.0, 1.0, "VJ=", "%") * self.speed_scale
            return MoveJ(target=targets[0], velocity=vj, **common)
        speed = self._option(opts["V"], frame, 0.0, top, "V=", "mm/s") * self.speed_scale
        if m.kind == "MOVL":
            return MoveL(target=targets[0], speed=speed, **common)
        if m.kind == "MOVC":
            return MoveC(via=targets[0], target=targets[1], speed=speed, **common)
        mode = "interpolate"
        if "MODE" in opts and opts["MODE"].value.expr.name == "CONTROL":
            mode = "control"
        return MoveS(points=tuple(targets), speed=speed, mode=mode, **common)

    def _option(self, opt: n.Option, frame: CallFrame, lo: float, hi: float, what: str,
                unit: str) -> float:
        """An option's value in SI, checked against (lo, hi] (a zone may also be 0)."""
        written = self._num(opt.value.expr, frame)
        value = to_si(written, opt.value.unit)
        if not (lo < value <= hi or (what == "Z=" and value == 0.0)):
            limit = hi / to_si(1.0, unit)
            raise self._error(f"{what}{written:g}{unit} is out of range: it must be above "
                              f"{'or at ' if what == 'Z=' else ''}0{unit} and at most "
                              f"{limit:g}{unit}", opt.value)
        return value

    def _target(self, t: n.Target, frame: CallFrame, joint_ok: bool):
        ref = t.point if isinstance(t, n.Offset) else t
        pdef = frame.program.points[ref.name]
        q = np.radians(pdef.joint) if pdef.joint is not None else None
        if isinstance(t, n.Offset):
            if pdef.cart is None:
                # A joint-only point: offset its TCP pose as the frame sees it.
                world2tcp = self.robot.fk(q, tool=self.tool)
                frame2tcp = world2tcp if self.world2frame is None else \
                    np.linalg.inv(self.world2frame) @ world2tcp
            else:
                frame2tcp = cart_to_matrix(pdef.cart)
            frame2tcp = frame2tcp.copy()
            frame2tcp[:3, 3] += 1e-3 * np.array([self._num(e, frame) for e in (t.dx, t.dy, t.dz)])
        elif q is not None and (joint_ok or pdef.cart is None):
            return JointTarget(q=q, name=pdef.text)
        else:
            frame2tcp = cart_to_matrix(pdef.cart)
        world2tcp = frame2tcp if self.world2frame is None else self.world2frame @ frame2tcp
        name = f"OFFS({pdef.text}, ...)" if isinstance(t, n.Offset) else pdef.text
        solutions = self._reach.solutions_by_conf(world2tcp, self.tool)
        if not solutions:
            xyz = ", ".join(f"{v * 1e3:.1f}" for v in world2tcp[:3, 3])
            raise self._error(f"point {name} is out of reach: no joint solution within the "
                              f"limits for x, y, z = {xyz} mm", t)
        if q is None and pdef.conf is not None:
            if pdef.conf not in solutions and "" not in solutions:
                raise self._error(f"point {name} cannot be reached in CONF={pdef.conf}; it can "
                                  f"in CONF={', '.join(sorted(solutions))}", t)
            # The configuration asked for, as the hint the planner starts its IK from.
            q = solutions.get(pdef.conf, solutions.get(""))
        return CartesianTarget(pose=world2tcp, name=pdef.text, q_hint=q, config=pdef.conf)
