"""The arm's rigid-body dynamics with a payload, and the joints' friction (SI units).

Pure functions on arrays around one :class:`ArmDynamics` (a Pinocchio model with its data):

- :func:`gravity_torque` ``g(q)``;
- :func:`inverse_dynamics` ``tau = M(q) qdd + C(q, qd) qd + g(q) - J(q)^T w`` (Pinocchio ``rnea``);
- :func:`forward_dynamics` ``qdd = M(q)^-1 (tau - C qd - g + J^T w)`` (Pinocchio ``aba``);
- :func:`friction_torque`: viscous, Coulomb and the gear's efficiency loss;
- :func:`mass_matrix`, :func:`energy` (kinetic, potential).

What the model includes: the six links' masses, centres of mass and inertias from the robot file
(``link`` blocks, assumed values), the motors' rotor inertia reflected through the gear as
Pinocchio's ``armature`` (``rotor_inertia * N**2`` at the joint), a payload at the flange (mass,
centre of gravity, optional inertia: as ABB's ``loaddata`` / KUKA's ``LOAD_DATA``), an external
wrench at a point of the flange (a collision), and friction. What it leaves out: joint and gear
elasticity, stiction (the Coulomb term is smoothed to zero at rest, :data:`SMOOTHING_VELOCITY`),
motor electrical dynamics, temperature.

Joint ``i``'s torque here is at the joint (the gear's output), in N m; gravity points along the
world's -z (9.81 m/s^2), with the robot's base transform in the model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from controller.robot.pinocchio_model import FLANGE_FRAME, PinocchioArm

#: [rad/s] velocity over which the Coulomb and efficiency terms reach 76 % (tanh(1)) of their
#: value: a smooth sign, so the plant's integrator does not chatter at rest (assumed).
SMOOTHING_VELOCITY = 0.02
MAX_PAYLOAD_MASS = 100.0    # [kg] a bound for input checking, far above any arm of this class
MAX_PAYLOAD_OFFSET = 2.0    # [m] centre of gravity from the flange


@dataclass(frozen=True, eq=False)
class Payload:
    """The load at the flange: mass [kg], centre of gravity ``cog`` (3,) [m] in the flange frame,
    ``inertia`` (3, 3) [kg m^2] about the centre of gravity in flange axes (zeros: a point mass).

    Build with :meth:`of` (checks the numbers); :data:`NO_PAYLOAD` is the empty flange.
    """

    mass: float = 0.0
    cog: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    @classmethod
    def of(cls, mass: float, cog=(0.0, 0.0, 0.0), inertia=None) -> "Payload":
        """A checked payload; ``inertia`` is (3, 3), or (3,) principal moments, or None.

        Raises
        ------
        ValueError
            Naming the bad value: a mass outside [0, 100] kg, a centre of gravity beyond 2 m,
            a non-finite number or an inertia that is not a physical one.
        """
        mass = float(mass)
        if not math.isfinite(mass) or not 0.0 <= mass <= MAX_PAYLOAD_MASS:
            raise ValueError(f"payload mass must be 0 to {MAX_PAYLOAD_MASS:g} kg, got {mass!r}")
        cog = np.asarray(cog, dtype=float).reshape(-1)
        if cog.shape != (3,) or not np.all(np.isfinite(cog)):
            raise ValueError(f"payload centre of gravity must be 3 finite numbers [m], got {cog!r}")
        if np.linalg.norm(cog) > MAX_PAYLOAD_OFFSET:
            raise ValueError(f"payload centre of gravity is {np.linalg.norm(cog):.3g} m from the flange; "
                             f"at most {MAX_PAYLOAD_OFFSET:g} m")
        if inertia is None:
            I = np.zeros((3, 3))
        else:
            I = np.asarray(inertia, dtype=float)
            I = np.diag(I) if I.shape == (3,) else I
            if I.shape != (3, 3) or not np.all(np.isfinite(I)) or not np.allclose(I, I.T):
                raise ValueError("payload inertia must be 3 principal moments or a symmetric (3, 3) tensor [kg m^2]")
            a, b, c = np.linalg.eigvalsh(I)
            if a < 0 or a + b < c * (1 - 1e-9):
                raise ValueError(f"payload inertia is not physical: principal moments {a:.3g}, {b:.3g}, "
                                 f"{c:.3g} kg m^2 must be >= 0 and each at most the sum of the other two")
        return cls(mass=mass, cog=cog, inertia=I)

    def __bool__(self) -> bool:
        return self.mass > 0.0

    def same(self, other: "Payload") -> bool:
        """The same mass, centre of gravity and inertia."""
        return (self.mass == other.mass and np.array_equal(self.cog, other.cog)
                and np.array_equal(self.inertia, other.inertia))


NO_PAYLOAD = Payload()


@dataclass
class ArmDynamics:
    """A Pinocchio model of the arm with armature and a payload, its data, and the friction
    parameters. Not thread-safe (one ``data`` workspace): one instance per thread.

    Attributes
    ----------
    model, data : pinocchio.Model, pinocchio.Data
    payload : Payload
    viscous, coulomb, efficiency : ndarray (6,)
        [N m s/rad], [N m] at the joint, and the gears' efficiency (0, 1].
    flange : pinocchio.SE3
        The flange in joint 6's frame.
    """

    model: pin.Model
    data: pin.Data
    payload: Payload
    viscous: np.ndarray
    coulomb: np.ndarray
    efficiency: np.ndarray
    flange: pin.SE3
    _bare: pin.Model = field(repr=False, default=None)

    @classmethod
    def of_robot(cls, robot, payload: Payload = NO_PAYLOAD, armature: bool = True) -> "ArmDynamics":
        """From a :class:`~controller.robot.model.RobotModel`: its links, its motors' rotor
        inertia through the gears (``armature``) and its friction; then ``payload``."""
        arm = PinocchioArm.from_robot(robot)
        bare = arm.model.copy()
        if armature:
            bare.armature = np.array([j.drive.rotor_inertia * j.gear_ratio ** 2 for j in robot.joints])
        flange = bare.frames[bare.getFrameId(FLANGE_FRAME)].placement
        dyn = cls(model=bare, data=bare.createData(), payload=NO_PAYLOAD,
                  viscous=np.array([j.friction.viscous for j in robot.joints]),
                  coulomb=np.array([j.friction.coulomb for j in robot.joints]),
                  efficiency=np.array([j.gear_efficiency for j in robot.joints]),
                  flange=flange.copy(), _bare=bare)
        return dyn.with_payload(payload)

    def with_payload(self, payload: Payload) -> "ArmDynamics":
        """The same arm carrying ``payload`` (a new model; this one is unchanged)."""
        model = self._bare.copy()
        if payload:
            body = pin.Inertia(payload.mass, payload.cog, payload.inertia)
            model.appendBodyToJoint(model.njoints - 1, body, self.flange)
        return ArmDynamics(model=model, data=model.createData(), payload=payload, viscous=self.viscous,
                           coulomb=self.coulomb, efficiency=self.efficiency, flange=self.flange,
                           _bare=self._bare)


def _rows(x, name: str) -> tuple[np.ndarray, bool]:
    x = np.asarray(x, dtype=float)
    if x.shape[-1:] != (6,) or x.ndim > 2:
        raise ValueError(f"{name} must be (6,) or (N, 6), got shape {x.shape}")
    return np.atleast_2d(x), x.ndim == 1


def tcp_forces(dyn: ArmDynamics, q: np.ndarray, wrench: np.ndarray, point=(0.0, 0.0, 0.0)) -> list:
    """Pinocchio external forces (one per joint, for ``rnea`` / ``aba``) of a wrench at the flange.

    Parameters
    ----------
    q : ndarray (6,)
        Joints [rad].
    wrench : ndarray (6,)
        ``[fx, fy, fz, mx, my, mz]`` [N, N m] in world axes, acting on the arm at ``point``.
    point : array (3,)
        Where the force acts, in the flange frame [m] (a tool's TCP).
    """
    model, data = dyn.model, dyn.data
    pin.forwardKinematics(model, data, q)
    last = model.njoints - 1
    at = data.oMi[last].act(dyn.flange.act(np.asarray(point, dtype=float)))
    f, m = np.asarray(wrench[:3], dtype=float), np.asarray(wrench[3:], dtype=float)
    world = pin.Force(f, m + np.cross(at, f))        # about the world origin
    forces = [pin.Force.Zero() for _ in range(model.njoints)]
    forces[last] = data.oMi[last].actInv(world)     # in joint 6's frame
    return forces


#: From this many samples on, :func:`inverse_dynamics` and :func:`gravity_torque` hand the whole
#: batch to Pinocchio's ``rneaInParallel`` (one call, on one thread, over a ``ModelPool`` of its
#: own) instead of one ``rnea`` call per sample from Python: about a third of the time for a
#: planned trajectory (``tests/benchmarks/bench_torque.py``); below it the pool's set-up costs more.
BATCH_FROM = 64


def _batch_rnea(dyn: ArmDynamics, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """Pinocchio's rnea of rows (N, 6) in one batched call; (N, 6). A pool per call, so that
    callers on several threads never share a workspace."""
    pool = pin.ModelPool(dyn.model, 1)
    tau = pin.rneaInParallel(1, pool, np.ascontiguousarray(q).T, np.ascontiguousarray(qd).T,
                             np.ascontiguousarray(qdd).T)
    return np.ascontiguousarray(tau.T)


def gravity_torque(dyn: ArmDynamics, q: np.ndarray) -> np.ndarray:
    """Joint torques [N m] holding the arm (and payload) still at ``q`` (6,) or (N, 6) [rad]."""
    rows, one = _rows(q, "q")
    if len(rows) >= BATCH_FROM:
        zero = np.zeros_like(rows)
        return _batch_rnea(dyn, rows, zero, zero)
    out = np.array([pin.computeGeneralizedGravity(dyn.model, dyn.data, r) for r in rows])
    return out[0] if one else out


def _per_row(algorithm, dyn: ArmDynamics, q, qd, x, name: str, wrench, point) -> np.ndarray:
    """``algorithm(model, data, q, qd, x[, fext])`` (Pinocchio's rnea or aba) for each row of
    ``q``, ``qd``, ``x`` ((6,) or (N, 6)), with the wrench's forces where one is given."""
    rows, one = _rows(q, "q")
    v, _ = _rows(qd, "qd")
    x, _ = _rows(x, name)
    out = np.empty_like(rows)
    for k in range(len(rows)):
        if wrench is None:
            out[k] = algorithm(dyn.model, dyn.data, rows[k], v[k], x[k])
        else:
            out[k] = algorithm(dyn.model, dyn.data, rows[k], v[k], x[k], tcp_forces(dyn, rows[k], wrench, point))
    return out[0] if one else out


def inverse_dynamics(dyn: ArmDynamics, q, qd, qdd, wrench=None, point=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Joint torques [N m] for motion ``q`` [rad], ``qd`` [rad/s], ``qdd`` [rad/s^2] (each (6,) or
    (N, 6)), without friction; ``wrench`` (6,) [N, N m] acting on the arm at ``point`` of the flange
    (see :func:`tcp_forces`) is taken by the arm, so the drives need that much less."""
    if wrench is None and np.ndim(q) == 2 and len(q) >= BATCH_FROM:
        rows, _ = _rows(q, "q")
        v, _ = _rows(qd, "qd")
        a, _ = _rows(qdd, "qdd")
        if not rows.shape == v.shape == a.shape:
            raise ValueError(f"q, qd and qdd must have the same shape, got {rows.shape}, {v.shape}, {a.shape}")
        return _batch_rnea(dyn, rows, v, a)
    return _per_row(pin.rnea, dyn, q, qd, qdd, "qdd", wrench, point)


def forward_dynamics(dyn: ArmDynamics, q, qd, tau, wrench=None, point=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Joint accelerations [rad/s^2] under joint torques ``tau`` [N m] (friction already in
    ``tau``), at ``q`` [rad] and ``qd`` [rad/s] ((6,) or (N, 6)); ``wrench`` as in
    :func:`inverse_dynamics`."""
    return _per_row(pin.aba, dyn, q, qd, tau, "tau", wrench, point)


def friction_torque(qd, viscous, coulomb, efficiency=None, load_torque=None,
                    smoothing: float = SMOOTHING_VELOCITY) -> np.ndarray:
    """Friction torque [N m] at the joints, opposing the motion (subtract it from the drive torque).

    ``viscous * qd + (coulomb + (1 - efficiency) |load_torque|) * tanh(qd / smoothing)``: the gear's
    efficiency loss grows with the torque it transmits (``load_torque``, e.g. the rigid-body
    torque), a common lumped model of strain-wave gears; the smooth sign makes it zero at rest.

    Parameters
    ----------
    qd : ndarray (6,) or (N, 6)
        Joint velocities [rad/s].
    viscous, coulomb : ndarray (6,)
        [N m s/rad], [N m].
    efficiency : ndarray (6,), optional
        Gear efficiencies (0, 1]; needs ``load_torque``.
    load_torque : ndarray like ``qd``, optional
        [N m] transmitted by the gears.
    smoothing : float
        [rad/s], > 0.
    """
    qd = np.asarray(qd, dtype=float)
    level = np.broadcast_to(np.asarray(coulomb, dtype=float), qd.shape)
    if efficiency is not None and load_torque is not None:
        level = level + (1.0 - np.asarray(efficiency, dtype=float)) * np.abs(load_torque)
    return np.asarray(viscous, dtype=float) * qd + level * np.tanh(qd / smoothing)


def mass_matrix(dyn: ArmDynamics, q: np.ndarray) -> np.ndarray:
    """Joint-space inertia ``M(q)`` (6, 6) [kg m^2] at ``q`` (6,) [rad], armature included."""
    M = pin.crba(dyn.model, dyn.data, np.asarray(q, dtype=float))
    return np.triu(M) + np.triu(M, 1).T


def energy(dyn: ArmDynamics, q: np.ndarray, qd: np.ndarray) -> tuple[float, float]:
    """``(kinetic, potential)`` energy [J] of the arm and payload (armature included in the
    kinetic part, potential relative to the world origin)."""
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    kinetic = 0.5 * float(qd @ mass_matrix(dyn, q) @ qd)
    potential = float(pin.computePotentialEnergy(dyn.model, dyn.data, q))
    return kinetic, potential
