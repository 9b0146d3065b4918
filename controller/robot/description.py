"""Robot files: the YAML description of an arm, validated and converted to SI units.

A robot file (see ``robots/sr4c.yaml``) is written in millimetres and degrees, because people
read and write it; everything returned here is in metres and radians, because the code computes
with it. This module is the only place those file units are converted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from controller.errors import RobotFileError
from controller.files_safe import load_yaml
from controller.motion.rotations import pose_to_matrix

ROBOTS_DIR = Path(__file__).parent / "robots"
N_JOINTS = 6

_DH_KEYS = ("a", "alpha", "d", "offset")
_JOINT_NUMBERS = ("max_velocity", "max_acceleration", "max_jerk")
_DRIVE_KEYS = (
    "rated_torque",
    "peak_torque",
    "rotor_inertia",
    "load_inertia",
    "velocity_bandwidth",
    "position_bandwidth",
)
_CART_KEYS = ("max_tcp_speed", "max_tcp_acceleration", "max_tcp_jerk", "max_orientation_speed")


@dataclass(frozen=True)
class DriveSpec:
    """Servo parameters of one axis, for the emulated drive's axis model (SI units).

    Torques in N m at the motor shaft, inertias in kg m^2 (rotor at the motor, load at the
    joint), bandwidths in Hz.
    """

    rated_torque: float
    peak_torque: float
    rotor_inertia: float
    load_inertia: float
    velocity_bandwidth: float
    position_bandwidth: float


@dataclass(frozen=True)
class LinkInertia:
    """The rigid body a joint moves (SI units), in the link's DH frame {i}.

    Attributes
    ----------
    mass : float
        [kg].
    com : ndarray, shape (3,)
        Centre of mass [m] in DH frame {i} (the frame at the link's far end).
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the centre of mass [kg m^2], axes of DH frame {i}.
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class FrictionSpec:
    """Joint friction at the joint side of the gear: viscous [N m s/rad], Coulomb [N m]."""

    viscous: float
    coulomb: float


@dataclass(frozen=True)
class JointSpec:
    """One joint: limits in rad, rad/s, rad/s^2, rad/s^3; encoder and gear; drive; its link's
    inertial data, friction and gear efficiency."""

    name: str
    lower: float
    upper: float
    max_velocity: float
    max_acceleration: float
    max_jerk: float
    encoder_increments: int
    gear_ratio: float
    drive: DriveSpec
    link: LinkInertia
    friction: FrictionSpec
    gear_efficiency: float


@dataclass(frozen=True)
class RobotDescription:
    """Everything a robot file says, in SI units.

    Attributes
    ----------
    dh : ndarray, shape (6, 4)
        Standard DH rows ``a [m], alpha [rad], d [m], offset [rad]``; ``theta = q + offset``.
    joints : tuple of JointSpec, length 6
    flange2tcp, world2base : ndarray, shape (4, 4)
        Tool and base transforms.
    home : ndarray, shape (6,)
        Home joint values [rad].
    max_tcp_speed, max_tcp_acceleration, max_tcp_jerk : float
        Cartesian limits [m/s, m/s^2, m/s^3].
    max_orientation_speed : float
        [rad/s].
    rated_payload : float or None
        The data sheet's rated payload [kg] (optional key ``rated_payload``).
    """

    name: str
    description: str
    source: str
    dh: np.ndarray
    joints: tuple[JointSpec, ...]
    flange2tcp: np.ndarray
    world2base: np.ndarray
    home: np.ndarray
    max_tcp_speed: float
    max_tcp_acceleration: float
    max_tcp_jerk: float
    max_orientation_speed: float
    rated_payload: float | None = None


def resolve_robot_path(name_or_path: str | Path) -> Path:
    """A shipped robot's name (``"sr4c"``) or a path to a robot file."""
    text = str(name_or_path)
    candidate = Path(text)
    if candidate.suffix in (".yaml", ".yml") or candidate.exists():
        return candidate
    shipped = ROBOTS_DIR / f"{text.lower()}.yaml"
    if shipped.exists():
        return shipped
    known = ", ".join(sorted(p.stem for p in ROBOTS_DIR.glob("*.yaml")))
    raise RobotFileError(text, [f"no robot named {text!r}: give a path to a .yaml file or one of: {known}"])


def load_description(name_or_path: str | Path) -> RobotDescription:
    """Read, validate and convert a robot file; raise :class:`RobotFileError` listing every problem."""
    path = resolve_robot_path(name_or_path)
    source = str(path)
    try:
        raw = load_yaml(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RobotFileError(source, ["file not found"]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotFileError(source, [f"cannot read: {exc}"]) from None
    except yaml.YAMLError as exc:
        raise RobotFileError(source, [f"not valid YAML: {exc}"]) from None
    return parse_description(raw, source)


def parse_description(raw: Any, source: str = "<robot>") -> RobotDescription:
    """Validate an already-parsed robot file (a dict in file units)."""
    checker = _Checker()
    if not isinstance(raw, dict):
        raise RobotFileError(source, ["top level: expected a mapping of keys (name, dh, joints, ...)"])
    name = raw.get("name")
    if not isinstance(name, str) or not name.strip():
        checker.problem("name", "missing key" if name is None else "must be a non-empty string")
        name = "?"
    description = str(raw.get("description", ""))

    dh_rows = checker.rows(raw, "dh")
    dh = np.zeros((N_JOINTS, 4))
    for i, row in enumerate(dh_rows[:N_JOINTS]):
        for j, key in enumerate(_DH_KEYS):
            dh[i, j] = checker.number(row, key, f"dh[{i}].{key}")
    dh[:, [0, 2]] *= 1e-3
    dh[:, [1, 3]] = np.radians(dh[:, [1, 3]])

    joints = []
    for i, row in enumerate(checker.rows(raw, "joints")[:N_JOINTS]):
        joints.append(_parse_joint(checker, row, i))

    flange2tcp = checker.pose(raw, "tool")
    world2base = checker.pose(raw, "base")
    home = checker.vector(raw, "home", N_JOINTS)
    for i, joint in enumerate(joints):
        if checker.failed_key("home") or checker.failed_key(f"joints[{i}].min"):
            continue
        if not (joint.lower <= math.radians(home[i]) <= joint.upper):
            checker.problem(f"home[{i}]", f"{home[i]:g} deg is outside {joint.name}'s limits "
                            f"[{math.degrees(joint.lower):g}, {math.degrees(joint.upper):g}]")
    cart = {key: checker.positive(raw, key, key) for key in _CART_KEYS}
    payload = checker.positive(raw, "rated_payload", "rated_payload") if "rated_payload" in raw else None
    checker.raise_if_any(source)
    return RobotDescription(
        name=name,
        description=description,
        source=source,
        dh=dh,
        joints=tuple(joints),
        flange2tcp=flange2tcp,
        world2base=world2base,
        home=np.radians(home),
        max_tcp_speed=cart["max_tcp_speed"] * 1e-3,
        max_tcp_acceleration=cart["max_tcp_acceleration"] * 1e-3,
        max_tcp_jerk=cart["max_tcp_jerk"] * 1e-3,
        max_orientation_speed=math.radians(cart["max_orientation_speed"]),
        rated_payload=payload,
    )


def _parse_joint(checker: "_Checker", row: dict, i: int) -> JointSpec:
    where = f"joints[{i}]"
    name = row.get("name", f"J{i + 1}")
    lower = checker.number(row, "min", f"{where}.min")
    upper = checker.number(row, "max", f"{where}.max")
    if lower >= upper and not checker.failed_key(f"{where}.min") and not checker.failed_key(f"{where}.max"):
        checker.problem(f"{where}.min", f"min ({lower:g}) must be less than max ({upper:g})")
    limits = [checker.positive(row, key, f"{where}.{key}") for key in _JOINT_NUMBERS]
    increments = checker.positive(row, "encoder_increments", f"{where}.encoder_increments")
    if increments != int(increments):
        checker.problem(f"{where}.encoder_increments", f"must be a whole number, got {increments:g}")
    gear = checker.positive(row, "gear_ratio", f"{where}.gear_ratio")
    drive_raw = row.get("drive")
    if not isinstance(drive_raw, dict):
        checker.problem(f"{where}.drive", "missing key" if drive_raw is None else "must be a mapping")
        drive_raw = {}
    drive_values = {key: checker.positive(drive_raw, key, f"{where}.drive.{key}") if drive_raw else 1.0
                    for key in _DRIVE_KEYS}
    if drive_raw and drive_values["peak_torque"] < drive_values["rated_torque"]:
        checker.problem(f"{where}.drive.peak_torque", "must be at least rated_torque")
    link = _parse_link(checker, row, where)
    friction_raw = checker.mapping(row, "friction", f"{where}.friction")
    friction = FrictionSpec(*(checker.non_negative(friction_raw, key, f"{where}.friction.{key}")
                              if friction_raw is not None else 0.0 for key in ("viscous", "coulomb")))
    efficiency = checker.number(row, "gear_efficiency", f"{where}.gear_efficiency")
    if not checker.failed_key(f"{where}.gear_efficiency") and not 0.0 < efficiency <= 1.0:
        checker.problem(f"{where}.gear_efficiency", f"must be in (0, 1], got {efficiency:g}")
        efficiency = 1.0
    return JointSpec(
        name=str(name),
        lower=math.radians(lower),
        upper=math.radians(upper),
        max_velocity=math.radians(limits[0]),
        max_acceleration=math.radians(limits[1]),
        max_jerk=math.radians(limits[2]),
        encoder_increments=int(increments),
        gear_ratio=gear,
        drive=DriveSpec(**drive_values),
        link=link,
        friction=friction,
        gear_efficiency=efficiency if efficiency > 0 else 1.0,
    )


def _parse_link(checker: "_Checker", row: dict, where: str) -> LinkInertia:
    """``link: {mass: kg, com: [x, y, z] mm, inertia: [ixx, iyy, izz, ixy, ixz, iyz] kg m^2}``."""
    key = f"{where}.link"
    raw = checker.mapping(row, "link", key)
    if raw is None:
        return LinkInertia(1.0, np.zeros(3), np.eye(3) * 1e-3)
    mass = checker.positive(raw, "mass", f"{key}.mass")
    com = checker.vector(raw, "com", 3, f"{key}.com") * 1e-3
    ixx, iyy, izz, ixy, ixz, iyz = checker.vector(raw, "inertia", 6, f"{key}.inertia")
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    if not checker.failed_key(f"{key}.inertia"):
        principal = np.linalg.eigvalsh(inertia)
        a, b, c = principal
        if principal.min() <= 0 or a + b < c * (1 - 1e-9):
            checker.problem(f"{key}.inertia", "not a physical inertia tensor (its principal moments "
                            f"{a:.3g}, {b:.3g}, {c:.3g} kg m^2 must be positive and each at most the sum "
                            "of the other two)")
            inertia = np.eye(3) * 1e-3
    else:
        inertia = np.eye(3) * 1e-3
    return LinkInertia(mass=mass, com=com, inertia=inertia)


class _Checker:
    """Collects ``key: reason`` problems instead of stopping at the first."""

    def __init__(self) -> None:
        self.problems: list[str] = []
        self._failed: set[str] = set()

    def problem(self, key: str, reason: str) -> None:
        self.problems.append(f"{key}: {reason}")
        self._failed.add(key)

    def failed_key(self, key: str) -> bool:
        return key in self._failed

    def number(self, mapping: dict, key: str, where: str) -> float:
        if key not in mapping:
            self.problem(where, "missing key")
            return 0.0
        value = mapping[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.problem(where, f"bad number {value!r}")
            return 0.0
        return float(value)

    def non_negative(self, mapping: dict, key: str, where: str) -> float:
        value = self.number(mapping, key, where)
        if where not in self._failed and value < 0:
            self.problem(where, f"must be zero or positive, got {value:g}")
            return 0.0
        return value

    def mapping(self, row: dict, key: str, where: str) -> dict | None:
        """A nested mapping, or None (with the problem noted) when missing or not a mapping."""
        value = row.get(key)
        if not isinstance(value, dict):
            self.problem(where, "missing key" if value is None else "must be a mapping")
            return None
        return value

    def positive(self, mapping: dict, key: str, where: str) -> float:
        value = self.number(mapping, key, where)
        if where not in self._failed and value <= 0:
            self.problem(where, f"must be positive, got {value:g}")
            return 1.0
        return value if where not in self._failed else 1.0

    def rows(self, raw: dict, key: str) -> list[dict]:
        rows = raw.get(key)
        if rows is None:
            self.problem(key, "missing key")
            return []
        if not isinstance(rows, list):
            self.problem(key, "must be a list with one entry per joint")
            return []
        if len(rows) != N_JOINTS:
            self.problem(key, f"wrong number of joints: {len(rows)} entries, expected {N_JOINTS}")
        good = []
        for i, row in enumerate(rows):
            if not isinstance(row, dict):
                self.problem(f"{key}[{i}]", "must be a mapping")
                good.append({})
            else:
                good.append(row)
        return good

    def vector(self, raw: dict, key: str, n: int, where: str | None = None) -> np.ndarray:
        where = key if where is None else where
        value = raw.get(key)
        if value is None:
            self.problem(where, "missing key")
            return np.zeros(n)
        if not isinstance(value, list) or len(value) != n:
            self.problem(where, f"expected a list of {n} numbers, got {value!r}")
            return np.zeros(n)
        out = np.zeros(n)
        for i, item in enumerate(value):
            out[i] = self.number({"v": item}, "v", f"{where}[{i}]")
        if any(k.startswith(f"{where}[") for k in self._failed):
            self._failed.add(where)
        return out

    def pose(self, raw: dict, key: str) -> np.ndarray:
        """A ``[x, y, z, rx, ry, rz]`` pose in mm/deg, as a (4, 4) matrix in metres."""
        vec = self.vector(raw, key, 6)
        return pose_to_matrix(np.concatenate([vec[:3] * 1e-3, np.radians(vec[3:])]))

    def raise_if_any(self, source: str) -> None:
        if self.problems:
            raise RobotFileError(source, self.problems)
