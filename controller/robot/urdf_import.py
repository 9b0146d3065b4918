"""``controller robot import``: a robot file from a serial 6R URDF.

What a URDF says carries over as fact: the joint lines (turned into standard DH rows by
:mod:`controller.robot.chain_dh`), the base, the flange and a ``tcp`` link as the tool, joint
limits and velocities, each link's inertial (moved into its DH frame) and, where a
``<transmission>`` names a joint, its gear ratio with the effort as the motor's peak torque
through it. What a URDF does not say (accelerations, jerks, encoders, the drive's other data,
friction, switches, home, Cartesian limits) comes from its ``<robot_file_data>`` element when
``controller robot urdf`` wrote one (so an exported robot comes back whole), else it is filled
with plausible values and marked ``assumed`` in the file.
The written file says which IK the controller will use for it: an OPW or UR closed form with its
parameters, or the numeric IK and why.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from controller.motion.rotations import matrix_to_pose
from controller.robot.chain_dh import chain_to_dh
from controller.robot.description import parse_description
from controller.robot.urdf import EXTRA_JOINT_KEYS, EXTRA_KEYS
from controller.robot.urdf_read import UrdfChain, read_urdf

#: Link data for a URDF link without ``<inertial>`` (a small body, marked estimated).
_NO_INERTIAL = (0.5, np.zeros(3), np.eye(3) * 1e-3)


def _num(v: float, digits: int = 9) -> str:
    """A number for the file: rounding noise below 1e-``digits`` dropped, no float artefacts."""
    v = round(float(v), digits)
    text = format(v + 0.0, ".12g")
    if "e" in text and "." not in text.split("e")[0]:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}.0e{exponent}"
    return text


def _pose(T: np.ndarray) -> list[float]:
    """A (4, 4) transform as ``[x, y, z, rx, ry, rz]`` in mm and degrees."""
    p = matrix_to_pose(T)
    return [*(p[:3] * 1e3), *np.degrees(p[3:])]


def _assumed_gear(velocity_deg: float) -> int:
    """A gear that keeps the motor under 5000 rpm at the joint's top speed (assumed)."""
    return int(min(121, max(30, round(30000.0 / velocity_deg))))


def chain_to_raw(chain: UrdfChain, name: str) -> tuple[dict, list[str]]:
    """The robot file (a dict in file units) of a URDF chain, and notes for its header."""
    joints = chain.joints
    frames = np.array([j.frame for j in joints])
    dh = chain_to_dh(np.array([j.axis for j in joints]), frames[:, :3, 3], np.zeros(6), chain.flange,
                     x_hints=frames[:, :3, 0], origin_hints=frames[:, :3, 3])
    notes = []
    tool = np.linalg.inv(dh.frames[6]) @ (chain.tcp if chain.tcp is not None else chain.flange)
    if chain.tcp is None and not np.allclose(dh.flange_residual, np.eye(4), atol=1e-12):
        notes.append(f"the URDF's flange frame ({chain.flange_link}) is not on joint 6's axis with its z "
                     "along it: the difference is the default tool")
    rows, inertial_marks = [], []
    for i, joint in enumerate(joints):
        mass, com, inertia = joint.inertial if joint.inertial is not None else _NO_INERTIAL
        inertial_marks.append("from the URDF" if joint.inertial is not None else "estimated: the URDF has none")
        M = np.linalg.inv(dh.frames[i + 1]) @ joint.frame       # child link frame in DH frame i+1
        R = M[:3, :3]
        com_dh, inertia_dh = R @ com + M[:3, 3], R @ inertia @ R.T
        velocity = math.degrees(joint.velocity)
        gear = joint.reduction if joint.reduction is not None else _assumed_gear(velocity)
        peak = joint.effort / gear if joint.effort > 0 else 1.0
        rows.append({
            "name": joint.name, "min": math.degrees(joint.lower), "max": math.degrees(joint.upper),
            "max_velocity": velocity, "max_acceleration": 5 * velocity, "max_jerk": 50 * velocity,
            "encoder_increments": 131072, "gear_ratio": gear,
            "drive": {"rated_torque": peak / 3, "peak_torque": peak, "rotor_inertia": max(2e-6, peak / 3 * 4e-5),
                      "load_inertia": 1.0, "velocity_bandwidth": 100 if i < 3 else 120,
                      "position_bandwidth": 20 if i < 3 else 25},
            "link": {"mass": mass, "com": list(com_dh * 1e3),
                     "inertia": [inertia_dh[0, 0], inertia_dh[1, 1], inertia_dh[2, 2],
                                 inertia_dh[0, 1], inertia_dh[0, 2], inertia_dh[1, 2]]},
            "friction": {"viscous": 0.07 * peak / 3 * gear * 0.8, "coulomb": 0.05 * peak / 3 * gear * 0.8},
            "gear_efficiency": 0.8,
        })
    home = [min(max(0.0, r["min"]), r["max"]) for r in rows]
    raw = {"name": name, "description": f"imported from the URDF robot {chain.name!r}",
           "dh": [{"a": r[0] * 1e3, "alpha": math.degrees(r[1]), "d": r[2] * 1e3, "offset": math.degrees(r[3])}
                  for r in dh.dh],
           "joints": rows, "tool": _pose(tool), "base": _pose(dh.root2base), "home": home,
           "max_tcp_speed": 2000, "max_tcp_acceleration": 10000, "max_tcp_jerk": 100000,
           "max_orientation_speed": 360}
    notes += [f"inertial data of {joints[i].name}: {mark}" for i, mark in enumerate(inertial_marks)
              if mark != "from the URDF"]
    return raw, notes


def _with_load_inertia(raw: dict) -> None:
    """Each drive's nominal load inertia: the mass matrix's diagonal at home (assumed)."""
    from controller.robot.dynamics import ArmDynamics, mass_matrix
    from controller.robot.model import RobotModel

    robot = RobotModel(parse_description(raw, raw["name"]))
    M = mass_matrix(ArmDynamics.of_robot(robot, armature=False), robot.home)
    for i, row in enumerate(raw["joints"]):
        row["drive"]["load_inertia"] = max(float(M[i, i]), 1e-6)


def apply_extras(raw: dict, extras: dict | None) -> None:
    """Take the values of a ``<robot_file_data>`` element instead of the assumed ones."""
    if not extras:
        return
    raw.update({k: extras[k] for k in EXTRA_KEYS if k in extras})
    for row, more in zip(raw["joints"], extras["joints"]):
        for key in EXTRA_JOINT_KEYS:
            if key == "drive" and isinstance(more.get(key), dict):
                row["drive"].update({k: v for k, v in more["drive"].items() if k != "peak_torque"})
            elif key in more:
                row[key] = more[key]
        row["_from_file"] = True


def _inline(value) -> str:
    """A small mapping as YAML flow text, numbers through :func:`_num`."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_inline(v)}" for k, v in value.items()) + "}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    return _num(value, 12)


def render(raw: dict, header: list[str]) -> str:
    """Robot-file text of ``raw`` (file units), ``header`` lines as comments above it."""
    out = [f"# {line}" if line else "#" for line in header]
    top = "robot_file_data" if raw.get("_from_file") else "assumed: zero where the limits allow"
    out += [f"name: {json.dumps(str(raw['name']))}", f"description: {json.dumps(str(raw['description']))}", "",
            "# Standard DH (Formula 55), theta_i = q_i + offset_i; from the URDF's joint lines.", "dh:"]
    out += ["  - {" + ", ".join(f"{k}: {_num(row[k])}" for k in ("a", "alpha", "d", "offset")) + "}"
            for row in raw["dh"]]
    out += ["", "joints:"]
    for row in raw["joints"]:
        d, link, f = row["drive"], row["link"], row["friction"]
        gear_mark = "URDF transmission" if row.get("_gear_from_urdf") else "assumed"
        mark = "robot_file_data" if row.get("_from_file") else "assumed"
        out += [f"  - name: {row['name']}",
                f"    min: {_num(row['min'])}   # URDF", f"    max: {_num(row['max'])}   # URDF",
                f"    max_velocity: {_num(row['max_velocity'])}   # URDF, deg/s",
                f"    max_acceleration: {_num(row['max_acceleration'], 9)}   # {mark}",
                f"    max_jerk: {_num(row['max_jerk'], 9)}   # {mark}",
                f"    encoder_increments: {row['encoder_increments']}   # {mark}",
                f"    gear_ratio: {_num(row['gear_ratio'])}   # {gear_mark}",
                "    drive: {" + ", ".join(f"{k}: {_num(d[k], 12)}" for k in
                                           ("rated_torque", "peak_torque", "rotor_inertia", "load_inertia",
                                            "velocity_bandwidth", "position_bandwidth"))
                + f"}}   # peak_torque: URDF effort / gear; the rest {mark}",
                f"    link: {{mass: {_num(link['mass'])}, com: [{', '.join(_num(c) for c in link['com'])}], "
                f"inertia: [{', '.join(_num(v, 12) for v in link['inertia'])}]}}",
                f"    friction: {_inline(f)}   # {mark}",
                f"    gear_efficiency: {_num(row['gear_efficiency'])}   # {mark}"]
        if "switches" in row:
            out.append(f"    switches: {_inline(row['switches'])}   # {mark}")
    out += ["", "# x y z rx ry rz (mm, deg): the tool on the flange, the base in the URDF's root frame.",
            f"tool: [{', '.join(_num(v) for v in raw['tool'])}]",
            f"base: [{', '.join(_num(v) for v in raw['base'])}]",
            f"home: [{', '.join(_num(v) for v in raw['home'])}]   # {top}"]
    if raw.get("rated_payload") is not None:
        out.append(f"rated_payload: {_num(raw['rated_payload'])}   # kg, {top}")
    out += [f"{k}: {_num(raw[k])}   # {top}" for k in ("max_tcp_speed", "max_tcp_acceleration", "max_tcp_jerk",
                                                      "max_orientation_speed")]
    return "\n".join(out) + "\n"


def import_urdf(path: str | Path, name: str | None = None) -> tuple[str, "RobotModel"]:
    """The robot-file text of a URDF and the robot model it loads as.

    Raises :class:`~controller.errors.RobotFileError` for a URDF that is not a serial 6R arm
    (naming the element) or whose numbers make no valid robot file.
    """
    from controller.robot.model import RobotModel

    chain = read_urdf(path)
    raw, notes = chain_to_raw(chain, name or chain.name)
    for joint, row in zip(chain.joints, raw["joints"]):
        row["_gear_from_urdf"] = joint.reduction is not None
    clean = _clean(raw)              # rows share their drive dicts with raw
    _with_load_inertia(clean)
    apply_extras(raw, chain.extras)
    raw["_from_file"] = bool(chain.extras)
    robot = RobotModel(parse_description(_clean(raw), str(path)))
    header = [f"{raw['name']}: imported by `controller robot import` from {Path(path).name}",
              f"(URDF robot {chain.name!r}, root link {chain.root!r}, flange link {chain.flange_link!r}).",
              "Units: millimetres and degrees. Kinematics, limits, velocities and inertials are the URDF's;",
              ("values marked robot_file_data come from the URDF's <robot_file_data> (written by "
               "`controller robot urdf`)." if chain.extras else
               "values marked assumed are not in a URDF: check them against the arm's data sheet."),
              f"IK: {robot.ik_description}."] + [f"Note: {n}." for n in notes]
    return render(raw, header), robot


def _clean(raw: dict) -> dict:
    """``raw`` without the private marks render reads."""
    return {**{k: v for k, v in raw.items() if not k.startswith("_")},
            "joints": [{k: v for k, v in r.items() if not k.startswith("_")} for r in raw["joints"]]}
