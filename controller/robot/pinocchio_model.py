"""The arm as a Pinocchio model: built from the DH rows, or loaded from a URDF.

Pinocchio is the independent engine: the numeric IK runs on it, and the tests check the numpy
closed-form kinematics (:class:`~controller.robot.model.RobotModel`) against it and against the
model Pinocchio's own URDF loader builds from :mod:`controller.robot.urdf`'s export.

Joint ``i``'s Pinocchio configuration is the controller's joint value ``q_i`` (the DH zero
offset sits in the joint placement), so ``q`` passes unchanged between the two.
Each joint carries its link's rigid body (mass, centre of mass, inertia from the robot file's
``link`` block, given in the DH frame {i} and moved here into the joint's frame), so Pinocchio's
dynamics (``rnea``, ``aba``, ``computeGeneralizedGravity``) apply to the model as built; motor
rotor inertia (armature), friction and the payload are added by :mod:`controller.robot.dynamics`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from controller.robot.model import RobotModel

FLANGE_FRAME = "flange"
TCP_FRAME = "tcp"


def _rz(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def _rx(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    T = np.eye(4)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def _trans(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


def dh_placements(dh: np.ndarray, world2base: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
    """Fixed transforms of a standard-DH chain seen as revolute-z joints.

    Parameters
    ----------
    dh : ndarray, shape (6, 4)
        ``a, alpha, d, offset`` [m, rad].
    world2base : ndarray, shape (4, 4)

    Returns
    -------
    placements : list of 6 ndarrays (4, 4)
        Joint ``i``'s frame relative to joint ``i-1``'s (the first relative to the world), such
        that ``placement_i @ Rz(q_i)`` chains to Formula 55 with ``theta_i = q_i + offset_i``.
    joint6_to_flange : ndarray, shape (4, 4)
    """
    placements = []
    previous = world2base
    for a, alpha, d, offset in dh:
        placements.append(previous @ _rz(offset))
        previous = _trans(0, 0, d) @ _trans(a, 0, 0) @ _rx(alpha)
    return placements, previous


def dh_link_transforms(dh: np.ndarray) -> list[np.ndarray]:
    """Per DH row, ``Trans(0,0,d) Trans(a,0,0) Rot(x, alpha)`` (4, 4): DH frame {i} in joint i's frame.

    Parameters
    ----------
    dh : ndarray, shape (6, 4)
        ``a, alpha, d, offset`` [m, rad].
    """
    return [_trans(0, 0, d) @ _trans(a, 0, 0) @ _rx(alpha) for a, alpha, d, _offset in dh]


def link_inertia_in_joint_frame(link, link_transform: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """A link's ``(mass [kg], com (3,) [m], inertia (3, 3) [kg m^2] about the com)`` in its joint's
    frame, from the robot file's values in DH frame {i} (``link_transform`` from
    :func:`dh_link_transforms`)."""
    R, p = link_transform[:3, :3], link_transform[:3, 3]
    return link.mass, R @ link.com + p, R @ link.inertia @ R.T


@dataclass
class PinocchioArm:
    """A Pinocchio model with its data and the ids of the ``flange`` and ``tcp`` frames.

    :meth:`frame_pose`, :meth:`fk` and :meth:`jacobian` use the one ``data`` workspace: use
    one instance per thread for those (the numeric IK makes its own workspace per call).
    """

    model: pin.Model
    data: pin.Data
    flange_id: int
    tcp_id: int

    @classmethod
    def from_robot(cls, robot: "RobotModel") -> "PinocchioArm":
        """Build the model from the robot's DH rows, base, tool and joint limits."""
        model = pin.Model()
        model.name = robot.name
        placements, joint6_to_flange = dh_placements(robot.dh, robot.world2base)
        parent = 0
        for i, (placement, link_T) in enumerate(zip(placements, dh_link_transforms(robot.dh))):
            joint = robot.joints[i]
            effort = np.array([joint.drive.peak_torque * joint.gear_ratio])
            parent = model.addJoint(parent, pin.JointModelRZ(), pin.SE3(placement), joint.name,
                                    effort, np.array([joint.max_velocity]),
                                    np.array([joint.lower]), np.array([joint.upper]))
            mass, com, inertia = link_inertia_in_joint_frame(joint.link, link_T)
            model.appendBodyToJoint(parent, pin.Inertia(mass, com, inertia), pin.SE3.Identity())
        model.addFrame(pin.Frame(FLANGE_FRAME, parent, pin.SE3(joint6_to_flange), pin.FrameType.OP_FRAME))
        model.addFrame(pin.Frame(TCP_FRAME, parent, pin.SE3(joint6_to_flange @ robot.flange2tcp),
                                 pin.FrameType.OP_FRAME))
        return cls._with_frames(model)

    @classmethod
    def from_urdf(cls, urdf: str | Path) -> "PinocchioArm":
        """Load a URDF file (path) or URDF text with Pinocchio's own parser.

        The URDF must have links named ``flange`` and ``tcp`` (as :mod:`controller.robot.urdf`
        writes), which Pinocchio turns into frames.
        """
        text = str(urdf)
        if text.lstrip().startswith("<"):
            model = pin.buildModelFromXML(text)
        else:
            model = pin.buildModelFromUrdf(text)
        return cls._with_frames(model)

    @classmethod
    def _with_frames(cls, model: pin.Model) -> "PinocchioArm":
        for name in (FLANGE_FRAME, TCP_FRAME):
            if not model.existFrame(name):
                raise ValueError(f"the Pinocchio model {model.name!r} has no frame {name!r}")
        return cls(model=model, data=model.createData(), flange_id=model.getFrameId(FLANGE_FRAME),
                   tcp_id=model.getFrameId(TCP_FRAME))

    def frame_pose(self, q: np.ndarray, frame_id: int | None = None) -> np.ndarray:
        """``world2frame`` (4, 4) [m] at joints ``q`` (6,) [rad]; the TCP frame by default."""
        fid = self.tcp_id if frame_id is None else frame_id
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return self.data.oMf[fid].homogeneous.copy()

    def fk(self, q: np.ndarray) -> np.ndarray:
        """TCP poses for (6,) or (N, 6) joints → (4, 4) or (N, 4, 4), one Pinocchio call per row."""
        q = np.asarray(q, dtype=float)
        if q.ndim == 1:
            return self.frame_pose(q)
        return np.stack([self.frame_pose(row) for row in q])

    def jacobian(self, q: np.ndarray, frame_id: int | None = None) -> np.ndarray:
        """Frame Jacobian (6, 6) in ``LOCAL_WORLD_ALIGNED``: linear rows first, world axes."""
        fid = self.tcp_id if frame_id is None else frame_id
        q = np.asarray(q, dtype=float)
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return pin.getFrameJacobian(self.model, self.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).copy()
