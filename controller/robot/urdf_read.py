"""Reading a serial 6R arm out of a URDF: its joints, limits, inertials and flange, checked.

A URDF from outside is hostile input: the file is size-limited, refused with a document type
(entity declarations), and every number must be finite; the kinematic tree must be one chain of
exactly six revolute (or continuous) joints from the root, fixed joints allowed anywhere. Each
problem is reported with the element it is in. The chain is returned at ``q = 0`` in the root
link's frame: each joint's axis line and its child link's frame, the flange (``tool0``, else
``flange``, else link 6 itself) and an optional ``tcp`` link below it.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from controller.errors import RobotFileError
from controller.motion.rotations import pose_to_matrix

MAX_URDF_BYTES = 4_000_000
MAX_ELEMENTS = 2_000
_MOVING = ("revolute", "continuous")
_FLANGE_NAMES = ("tool0", "flange")


@dataclass(frozen=True)
class UrdfJoint:
    """One of the six moving joints at ``q = 0`` (root frame, SI units).

    ``axis`` (3,) its positive direction, ``frame`` (4, 4) its child link's frame; ``lower``,
    ``upper`` [rad] (+-2 pi for a continuous joint without limits), ``velocity`` [rad/s], ``effort``
    [N m]; ``reduction`` the transmission's mechanical reduction if one names this joint;
    ``inertial`` ``(mass [kg], com (3,) [m], inertia (3, 3) [kg m^2])`` in the child link's frame,
    or None.
    """

    name: str
    axis: np.ndarray
    frame: np.ndarray
    lower: float
    upper: float
    velocity: float
    effort: float
    reduction: float | None
    inertial: tuple[float, np.ndarray, np.ndarray] | None


@dataclass(frozen=True)
class UrdfChain:
    """The arm: its name, root link, six joints, the flange and tcp frames (root frame, q = 0)."""

    name: str
    root: str
    joints: tuple[UrdfJoint, ...]
    flange: np.ndarray
    flange_link: str
    tcp: np.ndarray | None
    extras: dict | None = None   # <robot_file_data>: what `controller robot urdf` adds (JSON)


def _numbers(text: str | None, n: int, where: str, problems: list[str], default=None) -> np.ndarray:
    if text is None:
        if default is None:
            problems.append(f"{where}: missing")
            return np.zeros(n)
        return np.asarray(default, dtype=float)
    parts = text.split()
    try:
        values = np.array([float(p) for p in parts])
    except ValueError:
        values = np.array([])
    if values.shape != (n,) or not np.all(np.isfinite(values)):
        problems.append(f"{where}: expected {n} finite numbers, got {text!r}")
        return np.zeros(n) if default is None else np.asarray(default, dtype=float)
    return values


def _origin(element: ET.Element | None, where: str, problems: list[str]) -> np.ndarray:
    """An ``<origin xyz rpy>`` as a (4, 4) transform (identity when absent)."""
    if element is None:
        return np.eye(4)
    xyz = _numbers(element.get("xyz"), 3, f"{where} origin xyz", problems, (0, 0, 0))
    rpy = _numbers(element.get("rpy"), 3, f"{where} origin rpy", problems, (0, 0, 0))
    return pose_to_matrix(np.concatenate([xyz, rpy]))


def _number(element: ET.Element | None, key: str, where: str, problems: list[str],
            default: float | None = None) -> float:
    raw = None if element is None else element.get(key)
    if raw is None:
        if default is None:
            problems.append(f"{where}: {key} missing")
            return 0.0
        return default
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        problems.append(f"{where}: {key} must be a finite number, got {raw!r}")
        return 0.0 if default is None else default
    return value


def _inertial(link: ET.Element, problems: list[str]):
    node = link.find("inertial")
    if node is None:
        return None
    where = f"link {link.get('name')!r} inertial"
    mass = _number(node.find("mass"), "value", where + " mass", problems)
    T = _origin(node.find("origin"), where, problems)
    i = node.find("inertia")
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    ixx, ixy, ixz, iyy, iyz, izz = (_number(i, k, where + " inertia", problems, 0.0) for k in keys)
    I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    R = T[:3, :3]
    return mass, T[:3, 3].copy(), R @ I @ R.T


def read_urdf(path: str | Path) -> UrdfChain:
    """Parse and check a URDF file; raise :class:`RobotFileError` listing every problem."""
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise RobotFileError(source, [f"cannot read: {exc}"]) from None
    if len(data) > MAX_URDF_BYTES:
        raise RobotFileError(source, [f"{len(data)} bytes: larger than the {MAX_URDF_BYTES}-byte limit for a URDF"])
    if b"<!DOCTYPE" in data or b"<!ENTITY" in data:
        raise RobotFileError(source, ["document type or entity declarations are not accepted in a URDF"])
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise RobotFileError(source, [f"not valid XML: {exc}"]) from None
    if root.tag != "robot":
        raise RobotFileError(source, [f"top element is <{root.tag}>, expected <robot>"])
    if sum(1 for _ in root.iter()) > MAX_ELEMENTS:
        raise RobotFileError(source, [f"more than {MAX_ELEMENTS} elements: not a single arm"])
    problems: list[str] = []
    links = {link.get("name"): link for link in root.findall("link")}
    joints = root.findall("joint")
    children: dict[str, list[ET.Element]] = {}
    child_links = set()
    for joint in joints:
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None or parent.get("link") not in links or child.get("link") not in links:
            problems.append(f"joint {joint.get('name')!r}: parent and child must name links of this file")
            continue
        children.setdefault(parent.get("link"), []).append(joint)
        child_links.add(child.get("link"))
    roots = [name for name in links if name not in child_links]
    if problems or len(roots) != 1:
        raise RobotFileError(source, problems or [f"expected one root link, found {len(roots)}: {roots}"])
    reductions = _reductions(root, problems)
    moving: list[UrdfJoint] = []
    frames = {roots[0]: np.eye(4)}
    link = roots[0]
    while True:
        below = children.get(link, [])
        ahead = [j for j in below if _leads_to_motion(j, children)]
        if len(ahead) > 1:
            raise RobotFileError(source, [f"link {link!r}: moving joints in more than one branch: not a serial arm"])
        for joint in below:   # fixed side branches: their frames, for the flange and tcp
            _place_fixed(joint, frames, children, problems)
        if not ahead:
            break
        joint = ahead[0]
        where = f"joint {joint.get('name')!r}"
        kind = joint.get("type")
        if kind == "fixed":   # placed above; the chain goes on through it
            link = joint.find("child").get("link")
            continue
        if kind not in _MOVING:
            raise RobotFileError(source, [f"{where}: type {kind!r}; only revolute, continuous and fixed joints are supported"])
        child = joint.find("child").get("link")
        T = frames[link] @ _origin(joint.find("origin"), where, problems)
        axis = _numbers(joint.find("axis").get("xyz") if joint.find("axis") is not None else None, 3,
                        f"{where} axis", problems, (1, 0, 0))
        norm = float(np.linalg.norm(axis))
        if norm < 1e-9:
            problems.append(f"{where} axis: must not be zero")
            norm, axis = 1.0, np.array([0.0, 0.0, 1.0])
        limit = joint.find("limit")
        span = math.pi * 2 if kind == "continuous" else None
        lower = _number(limit, "lower", where + " limit", problems, -span if span else None)
        upper = _number(limit, "upper", where + " limit", problems, span)
        if not lower < upper:
            problems.append(f"{where} limit: lower ({lower:g}) must be below upper ({upper:g})")
        velocity = _number(limit, "velocity", where + " limit", problems)
        if velocity <= 0:
            problems.append(f"{where} limit: velocity must be positive (rad/s), got {velocity:g}")
        effort = _number(limit, "effort", where + " limit", problems, 0.0)
        frames[child] = T
        moving.append(UrdfJoint(name=str(joint.get("name")), axis=T[:3, :3] @ (axis / norm), frame=T,
                                lower=lower, upper=upper, velocity=velocity, effort=max(effort, 0.0),
                                reduction=reductions.get(joint.get("name")),
                                inertial=_inertial(links[child], problems)))
        link = child
    if len(moving) != 6:
        problems.append(f"the chain has {len(moving)} moving joints; a six-axis arm has 6")
    if problems:
        raise RobotFileError(source, problems)
    flange_link = next((n for n in _FLANGE_NAMES if n in frames and n not in (roots[0],)), link)
    tcp = frames.get("tcp")
    return UrdfChain(name=str(root.get("name") or Path(path).stem), root=roots[0], joints=tuple(moving),
                     flange=frames[flange_link], flange_link=flange_link, tcp=tcp,
                     extras=_extras(root, source))


def _extras(root: ET.Element, source: str) -> dict | None:
    """The ``<robot_file_data>`` JSON object, checked for its shape (its values are checked
    as a robot file's when the written file is parsed)."""
    node = root.find("robot_file_data")
    if node is None or not (node.text or "").strip():
        return None
    try:
        data = json.loads(node.text)
    except ValueError as exc:
        raise RobotFileError(source, [f"robot_file_data: not valid JSON: {exc}"]) from None
    joints = data.get("joints") if isinstance(data, dict) else None
    if not isinstance(joints, list) or len(joints) != 6 or not all(isinstance(j, dict) for j in joints):
        raise RobotFileError(source, ["robot_file_data: expected an object with six joint objects"])
    return data


def _leads_to_motion(joint: ET.Element, children: dict[str, list[ET.Element]], depth: int = 0) -> bool:
    if joint.get("type") != "fixed":
        return True
    if depth > MAX_ELEMENTS:
        return False
    return any(_leads_to_motion(j, children, depth + 1) for j in children.get(joint.find("child").get("link"), []))


def _place_fixed(joint: ET.Element, frames: dict, children: dict, problems: list[str], depth: int = 0) -> None:
    """Frames of the links a fixed joint (and fixed joints below it) hangs off a placed link."""
    if joint.get("type") != "fixed" or depth > MAX_ELEMENTS:
        return
    parent, child = joint.find("parent").get("link"), joint.find("child").get("link")
    if child in frames:
        return
    frames[child] = frames[parent] @ _origin(joint.find("origin"), f"joint {joint.get('name')!r}", problems)
    for below in children.get(child, []):
        _place_fixed(below, frames, children, problems, depth + 1)


def _reductions(root: ET.Element, problems: list[str]) -> dict[str, float]:
    """``<transmission>`` mechanical reductions by joint name (ROS's SimpleTransmission)."""
    out = {}
    for trans in root.findall("transmission"):
        joint, actuator = trans.find("joint"), trans.find("actuator")
        node = None if actuator is None else actuator.find("mechanicalReduction")
        if joint is None or node is None or node.text is None:
            continue
        try:
            value = float(node.text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0):
            problems.append(f"transmission {trans.get('name')!r}: mechanicalReduction must be a positive number")
            continue
        out[joint.get("name")] = value
    return out
