"""The checks of motion instructions: their points, their options, and the robot's reach.

A mixin of the checker (:class:`controller.language.checker.Checker`): a MOVJ/MOVL/MOVC/MOVS
has the right number of distinct points, each option once with its unit and in range, and a
speed; each point it uses is defined, is a point (not a TOOL or FRAME), and (with a robot) is
reachable in its CONF with the TOOL and FRAME in effect, its JOINT and CART rows agreeing. Kept
apart because this is where the check meets the robot: the reach tests are queued per use and
run in batches (:meth:`MotionChecker.flush_reach`), one kinematics call per tool. The mixin
reports through the checker's ``at`` and reads its ``p``, ``robot``, ``reach``, ``tool``,
``frame`` and ``cell()``.
"""

from __future__ import annotations

import numpy as np

from controller.language import nodes as n
from controller.language.points import AGREE_ANGLE, AGREE_POSITION, CONF_RE, cart_to_matrix, conf_label
from controller.language.values import NUM

SPEED_OPTIONS = {"MOVJ": "VJ", "MOVL": "V", "MOVC": "V", "MOVS": "V"}
OPTION_DIMENSION = {"V": "speed", "VJ": "percent", "Z": "length", "ACC": "percent"}
OPTION_HELP = {"V": "V=100mm/s", "VJ": "VJ=20%", "Z": "Z=5mm", "ACC": "ACC=50%"}
MAX_ZONE_MM = 500.0
TARGET_COUNT = {"MOVJ": (1, 1), "MOVL": (1, 1), "MOVC": (2, 2), "MOVS": (2, 10_000)}
TARGET_HELP = {"MOVJ": "MOVJ P1", "MOVL": "MOVL P1",
               "MOVC": "MOVC VIA END (a via point and an end point)",
               "MOVS": "MOVS P1 P2 P3 (two or more points)"}


class MotionChecker:
    """Checks of motion instructions (see the module docstring)."""

    def stmt_Move(self, m: n.Move) -> None:
        lo, hi = TARGET_COUNT[m.kind]
        if not lo <= len(m.targets) <= hi:
            self.at(m.targets[min(len(m.targets), hi) - 1] if len(m.targets) > hi else m,
                    f"{m.kind} takes {lo if lo == hi else f'at least {lo}'} point"
                    f"{'s' if lo > 1 else ''}, got {len(m.targets)}: write {TARGET_HELP[m.kind]}")
        for target in m.targets:
            self.target(m, target)
        for a, b in zip(m.targets, m.targets[1:]):
            if isinstance(a, n.PointRef) and isinstance(b, n.PointRef) and a.name == b.name:
                if m.kind == "MOVC":
                    self.at(b, f"MOVC's via point and end point are both {b.text}: an arc needs "
                               "three distinct points")
                else:
                    self.at(b, f"MOVS goes from {a.text} to {b.text}: neighbouring points of a "
                               "spline must differ")
        seen: dict[str, n.Option] = {}
        speed_key = SPEED_OPTIONS[m.kind]
        for opt in m.options:
            if opt.key in seen:
                self.at(opt, f"{opt.key}{'' if opt.key == 'FINE' else '='} is given twice")
                continue
            seen[opt.key] = opt
            self.option(m, opt, speed_key)
        if "FINE" in seen and "Z" in seen:
            self.at(seen["Z"], "Z= and FINE contradict each other: FINE stops exactly at the "
                               "point, Z= blends past it; keep one")
        if speed_key not in seen and not ({"V", "VJ"} & set(seen)):
            what = "percent of the joints' top speed" if speed_key == "VJ" else "mm/s"
            self.at(m, f"{m.kind} needs a speed: add {speed_key}= in {what}, as in "
                       f"{OPTION_HELP[speed_key]}")

    def option(self, m: n.Move, opt: n.Option, speed_key: str) -> None:
        key = opt.key
        if key == "FINE":
            return
        if key == "MODE":
            if m.kind != "MOVS":
                self.at(opt, "MODE= belongs to MOVS only")
            elif not (isinstance(opt.value.expr, n.Name) and opt.value.unit is None
                      and opt.value.expr.name in ("THROUGH", "CONTROL")):
                self.at(opt.value, "MODE= is THROUGH (the spline passes through the points) or "
                                   "CONTROL (the points are its control vertices)")
            return
        if key in ("V", "VJ") and key != speed_key:
            if speed_key == "VJ":
                self.at(opt, f"{m.kind} takes its speed as VJ= (percent of the joints' top speed), "
                             "not V=: write VJ=20%")
            else:
                self.at(opt, f"{m.kind} takes its speed as V= in mm/s, not VJ=: write V=100mm/s")
            return
        if key not in OPTION_DIMENSION:
            allowed = ", ".join(["VJ=" if speed_key == "VJ" else "V=", "Z=", "FINE", "ACC="]
                                + (["MODE="] if m.kind == "MOVS" else []))
            self.at(opt, f"unknown option {key}= for {m.kind}: use {allowed}")
            return
        value = self.quantity(opt.value, OPTION_DIMENSION[key], f"{key}=")
        if value is None:
            return
        if key == "V":
            top = self.robot.description.max_tcp_speed * 1e3 if self.robot is not None else None
            if value <= 0:
                self.at(opt.value, "V= must be more than 0mm/s")
            elif top is not None and value > top:
                self.at(opt.value, f"V={value:g}mm/s is faster than the robot's top speed "
                                   f"{top:g}mm/s")
        elif key in ("VJ", "ACC") and not 0 < value <= 100:
            self.at(opt.value, f"{key}= is a percentage above 0% and at most 100%, got {value:g}%")
        elif key == "Z" and not 0 <= value <= MAX_ZONE_MM:
            self.at(opt.value, f"Z= is a zone radius from 0mm to {MAX_ZONE_MM:g}mm, "
                               f"got {value:g}mm "
                               "(FINE stops exactly)")

    def target(self, m: n.Move, target: n.Target) -> None:
        ref = target.point if isinstance(target, n.Offset) else target
        pdef = self.p.points.get(ref.name)
        if isinstance(target, n.Offset):
            for expr in (target.dx, target.dy, target.dz):
                self.expect(expr, NUM, "an offset in mm")
        if pdef is None:
            self.at(ref, f"undefined point '{ref.text}': define it in the POINTS table, as in "
                         f"{ref.text} = CART(x, y, z, rx, ry, rz)")
            return
        if pdef.kind in ("TOOL", "FRAME"):
            self.at(ref, f"{ref.text} is a {pdef.kind.lower()}, not a point: select it with "
                         f"{pdef.kind} {ref.text}")
            return
        if pdef.kind != "POINT" or self.reach is None:
            return
        if isinstance(target, n.Offset):
            offs = [self.const(e) for e in (target.dx, target.dy, target.dz)]
            if any(o is None for o in offs) or pdef.cart is None:
                return
        else:
            offs = [0.0, 0.0, 0.0]
        key = (ref.name + repr(offs), self.tool, self.frame)
        if key in self._checked_uses:
            return
        self._checked_uses.add(key)
        self.reachable(ref, pdef, offs)

    def reachable(self, ref: n.PointRef, pdef: n.PointDef, offs: list[float]) -> None:
        """Queue the robot test of one point use; :meth:`flush_reach` runs them in batches."""
        if pdef.cart is None:
            return      # joint point: its limits were checked in the table
        world2frame = self.transform(self.frame)
        where = "".join([f" with TOOL {self.tool}" if self.tool != "TOOL0" else "",
                         f" in FRAME {self.frame}" if self.frame != "WORLD" else ""])
        cart = list(pdef.cart)
        cart[:3] = [c + o for c, o in zip(cart[:3], offs)]
        world2tcp = cart_to_matrix(cart)
        if world2frame is not None:
            world2tcp = world2frame @ world2tcp
        use = (ref, pdef, world2tcp, where, any(offs))
        if pdef.joint is not None and not any(offs):
            self._pending_fk.setdefault(self.tool, []).append(use)
        else:
            self._pending_ik.setdefault(self.tool, []).append(use)

    def flush_reach(self) -> None:
        """Run the queued robot tests: FK agreement of JOINT and CART rows, and IK reach."""
        for tool_name, uses in self._pending_fk.items():
            q = np.radians([u[1].joint for u in uses])
            dist, angle = self.reach.disagreements(q, np.array([u[2] for u in uses]),
                                                   self.transform(tool_name))
            confs = self.reach.configurations_of_joints(q)
            for (ref, pdef, _, where, _), d, a, conf in zip(uses, dist, angle, confs):
                if d > AGREE_POSITION or a > AGREE_ANGLE:
                    self.at(ref, f"point {ref.text}: its JOINT values put the TCP {d * 1e3:.1f} mm "
                                 f"and {np.degrees(a):.2f} deg away from its CART values{where}: "
                                 "teach it again, or delete the wrong one of the two")
                elif pdef.conf is not None and CONF_RE.match(pdef.conf) and conf \
                        and conf != pdef.conf:
                    self.at(ref, f"point {ref.text}: CONF={pdef.conf} but its JOINT values are in "
                                 f"CONF={conf} ({conf_label(conf)}): correct CONF= or teach it "
                                 "again")
        for tool_name, uses in self._pending_ik.items():
            confs = self.reach.configurations_of_poses(np.array([u[2] for u in uses]),
                                                       self.transform(tool_name))
            for (ref, pdef, world2tcp, where, offset), reachable in zip(uses, confs):
                name = f"OFFS({ref.text}, ...)" if offset else ref.text
                if not reachable:
                    xyz = ", ".join(f"{v * 1e3:.1f}" for v in world2tcp[:3, 3])
                    self.at(ref, f"point {name} is out of reach{where}: no joint solution "
                                 f"within the limits for x, y, z = {xyz} mm")
                elif pdef.conf is not None and CONF_RE.match(pdef.conf) \
                        and "" not in reachable and pdef.conf not in reachable:
                    self.at(ref, f"point {name} cannot be reached in CONF={pdef.conf} "
                                 f"({conf_label(pdef.conf)}){where}; it can in "
                                 f"CONF={', '.join(sorted(reachable))}")
        self._pending_fk.clear()
        self._pending_ik.clear()

    def transform(self, name: str) -> np.ndarray | None:
        """The (4, 4) matrix of a TOOL or FRAME entry (None for TOOL0, WORLD or a broken one)."""
        if name not in self._transforms:
            pdef = self.p.points.get(name)
            ok = name not in ("TOOL0", "WORLD") and pdef is not None and pdef.cart is not None
            self._transforms[name] = cart_to_matrix(pdef.cart) if ok else None
            table = self.cell()[0]
            if pdef is None and table is not None and name not in ("TOOL0", "WORLD"):
                entry = table.get("TOOL", name) or table.get("FRAME", name)
                self._transforms[name] = entry.transform if entry is not None else None
        return self._transforms[name]
