"""The least-squares fit of a payload's parameters to the joint torques of a recorded run.

The arm is known (its links, rotor inertias and friction: the robot file's model, as the
controller's feed-forward uses it); what it does not explain is the payload's. The payload is a
rigid body on joint 6, so its torque is *linear* in its ten dynamic parameters in joint 6's
frame, ``phi = [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` (inertia about the frame's
origin): ``tau_payload = Y6(q, qd, qdd) phi``, with ``Y6`` joint 6's ten columns of Pinocchio's
joint-torque regressor (``computeJointTorqueRegressor``). Per sample ``k``,

    tau_k - friction(qd_k, tau_k) - rnea_arm(q_k, qd_k, qdd_k) = Y6(q_k, qd_k, qdd_k) phi + noise,

stacked over all samples and axes, solved by weighted least squares (each axis's rows weighted
by the inverse of its residual's spread, estimated in a first unweighted pass). The covariance
of ``phi`` is ``s^2 (A^T A)^-1`` of the weighted problem; mass, centre of gravity (``cog =
m c / m``) and the inertia about the centre of gravity (parallel axis theorem) carry it by
linear propagation (the map's Jacobian). The uncertainty is the fit's: it assumes the arm's
model exact and the noise white (a correlated noise or a wrong arm model is not in it).

Samples: the positions the drives report at each SYNC and the torque each reports for the
period ending there (the mean over the period); the motion of that period is its mid position
``(q_k + q_{k-1}) / 2``, its mean velocity ``(q_k - q_{k-1}) / T`` and the acceleration of the
mean velocities around it. An axis's equations where its speed is within
:data:`REVERSAL_BAND` of zero are left out: there the friction's smoothed sign changes within
the period and the period's mean torque is not the friction of its mean velocity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from controller.robot.dynamics import SMOOTHING_VELOCITY, ArmDynamics, Payload

#: Joint speeds [rad/s] between these bounds are left out of an axis's equations (see the
#: module docstring): above the first the axis moves (a standing axis's friction is zero), below
#: the second the friction's sign is changing.
REVERSAL_BAND = (0.05 * SMOOTHING_VELOCITY, 5.0 * SMOOTHING_VELOCITY)
#: [kg m^2] the error of the inertia that the arm's friction model leaves in the fit, added to the
#: fit's own spread (measured on the emulated arm: the loss friction's share that follows the
#: acceleration, up to 1e-3 kg m^2 for point masses of 1.2 and 3 kg; not in the residual's white
#: noise, so not in the fit's covariance). The inertia counts as identified only where its
#: largest principal moment is over three of these uncertainties.
INERTIA_MODEL_ERROR = 1e-3
#: The fit needs at least this many samples.
MIN_SAMPLES = 200
_GRAVITY = 9.81


class IdentificationError(ValueError):
    """A recording the fit cannot use (too short, not finite, no motion, a payload too light)."""


@dataclass(frozen=True)
class LoadEstimate:
    """The identified payload, each value with its standard deviation from the fit.

    Attributes
    ----------
    mass, mass_std : float
        [kg].
    cog, cog_std : ndarray (3,)
        Centre of gravity in the flange frame [m].
    inertia : ndarray (3, 3) or None
        About the centre of gravity, flange axes [kg m^2]; None where the run cannot tell it from
        zero (its largest principal moment under three of its uncertainties).
    inertia_std : ndarray (6,)
        ``[ixx, iyy, izz, ixy, ixz, iyz]`` uncertainties [kg m^2]: the fit's standard deviation
        and :data:`INERTIA_MODEL_ERROR`.
    residual_rms : ndarray (6,)
        Per axis, the torque the fit leaves unexplained [N m at the joint].
    samples : int
        Samples used.
    """

    mass: float
    mass_std: float
    cog: np.ndarray
    cog_std: np.ndarray
    inertia: np.ndarray | None
    inertia_std: np.ndarray
    residual_rms: np.ndarray
    samples: int

    def payload(self) -> Payload:
        """The estimate as a :class:`Payload` (mass and centre of gravity; the inertia where
        identified and physical). Raises ValueError for a mass or centre out of range."""
        inertia = self.inertia
        if inertia is not None:
            try:
                return Payload.of(max(self.mass, 0.0), self.cog, inertia)
            except ValueError:
                pass
        return Payload.of(max(self.mass, 0.0), self.cog)

    def as_dict(self) -> dict:
        """For the API and the CLI: kg and mm (the units of LOAD), kg m^2."""
        six = lambda I: [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]  # noqa: E731
        return {"mass": round(self.mass, 4), "mass_std": round(self.mass_std, 4),
                "cog_mm": [round(float(c) * 1e3, 2) for c in self.cog],
                "cog_std_mm": [round(float(c) * 1e3, 2) for c in self.cog_std],
                "inertia": None if self.inertia is None else [round(float(x), 6) for x in six(self.inertia)],
                "inertia_std": [round(float(x), 6) for x in self.inertia_std],
                "residual_rms_nm": [round(float(x), 4) for x in self.residual_rms],
                "samples": self.samples,
                "load": "LOAD({:g}, {:g}, {:g}, {:g})".format(round(self.mass, 3),
                                                             *(round(float(c) * 1e3, 1) for c in self.cog))}


def _motion(q: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, slice]:
    """Mid positions, mean velocities and accelerations of the periods ``2..N-2`` (see the
    module docstring), and the slice of the samples they belong to."""
    v = np.diff(q, axis=0) / period                    # v[k-1]: the mean velocity of period k
    mid = 0.5 * (q[1:] + q[:-1])
    a = (v[2:] - v[:-2]) / (2.0 * period)              # around the periods 2..N-2
    return mid[1:-1], v[1:-1], a, slice(2, len(q) - 1)


def _regressor_rows(dyn: ArmDynamics, q, qd, qdd) -> tuple[np.ndarray, np.ndarray]:
    """Per sample, the arm's own torque (rnea, armature included) (N, 6) and joint 6's ten
    regressor columns (N, 6, 10)."""
    model, data = dyn.model, dyn.data
    last = 10 * (model.njoints - 2)
    arm = np.empty_like(q)
    Y = np.empty((len(q), model.nv, 10))
    for k in range(len(q)):
        arm[k] = pin.rnea(model, data, q[k], qd[k], qdd[k])
        Y[k] = pin.computeJointTorqueRegressor(model, data, q[k], qd[k], qdd[k])[:, last:last + 10]
    return arm, Y


def _solve(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least squares ``A phi = b`` with columns scaled to unit norm: ``phi``, its covariance,
    the residual."""
    scale = np.linalg.norm(A, axis=0)
    scale[scale == 0.0] = 1.0
    As = A / scale
    phi_s, *_ = np.linalg.lstsq(As, b, rcond=None)
    r = b - As @ phi_s
    dof = max(1, len(b) - A.shape[1])
    cov_s = np.linalg.pinv(As.T @ As) * float(r @ r) / dof
    return phi_s / scale, cov_s / np.outer(scale, scale), r


def _parameters(phi: np.ndarray, flange: pin.SE3) -> np.ndarray:
    """``phi`` (joint 6's frame) -> ``[m, cog (3) in the flange frame, I about the cog (6)]``."""
    m = phi[0]
    c6 = phi[1:4] / m if m != 0.0 else np.zeros(3)
    Ixx, Ixy, Iyy, Ixz, Iyz, Izz = phi[4:]
    Io = np.array([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
    Ic = Io - m * (float(c6 @ c6) * np.eye(3) - np.outer(c6, c6))
    R = flange.rotation
    cf = R.T @ (c6 - flange.translation)
    If = R.T @ Ic @ R
    return np.array([m, *cf, If[0, 0], If[1, 1], If[2, 2], If[0, 1], If[0, 2], If[1, 2]])


def fit_load(dyn: ArmDynamics, q, tau, period: float, friction: bool = True) -> LoadEstimate:
    """Fit the payload to a recording (see the module docstring).

    Parameters
    ----------
    dyn : ArmDynamics
        The arm *without* payload (``ArmDynamics.of_robot(robot)``).
    q : array (N, 6)
        Actual joint positions at each SYNC [rad].
    tau : array (N, 6)
        Joint torques the drives reported for the period ending at each SYNC [N m at the joint].
    period : float
        [s].
    friction : bool
        Take the model's friction out of the torques first.

    Raises
    ------
    IdentificationError
        Fewer than :data:`MIN_SAMPLES` samples, shapes that differ, non-finite values, a payload
        too light to identify (mass not above three standard deviations).
    """
    q, tau = np.asarray(q, dtype=float), np.asarray(tau, dtype=float)
    if q.ndim != 2 or q.shape[1] != 6 or tau.shape != q.shape:
        raise IdentificationError(f"q and tau must both be (N, 6), got {q.shape} and {tau.shape}")
    if len(q) < MIN_SAMPLES:
        raise IdentificationError(f"{len(q)} samples; the fit needs at least {MIN_SAMPLES}")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(tau))):
        raise IdentificationError("the recording holds non-finite positions or torques")
    if not (math.isfinite(period) and period > 0):
        raise IdentificationError(f"period must be positive, got {period!r}")
    mid, v, a, rows = _motion(q, period)
    t = tau[rows]
    if friction:
        th = np.tanh(v / SMOOTHING_VELOCITY)
        t = t - dyn.viscous * v - (dyn.coulomb + (1.0 - dyn.efficiency) * np.abs(t)) * th
    arm, Y = _regressor_rows(dyn, mid, v, a)
    speed = np.abs(v)
    keep = (speed < REVERSAL_BAND[0]) | (speed > REVERSAL_BAND[1])     # (N, 6)
    b_all = t - arm
    # first pass: every axis's rows alike, scaled by its largest torque; then weighted by spread
    scale = np.maximum(np.max(np.abs(t), axis=0), 1e-6)
    weights = 1.0 / scale
    for _ in range(2):
        A = (Y * weights[None, :, None])[keep]
        b = (b_all * weights[None, :])[keep]
        phi, cov, r = _solve(A, b)
        resid = b_all - np.einsum("nij,j->ni", Y, phi)
        rms = np.sqrt(np.array([np.mean(resid[keep[:, i], i] ** 2) if keep[:, i].any() else 0.0
                                for i in range(6)]))
        weights = 1.0 / np.maximum(rms, 1e-3 * scale)
    est = _parameters(phi, dyn.flange)
    J = np.empty((10, 10))                  # d parameters / d phi, numerically
    for j in range(10):
        h = 1e-7 * max(1.0, abs(phi[j]))
        d = phi.copy()
        d[j] += h
        J[:, j] = (_parameters(d, dyn.flange) - est) / h
    std = np.sqrt(np.maximum(np.diag(J @ cov @ J.T), 0.0))
    if not est[0] > 3.0 * std[0]:
        raise IdentificationError(f"no payload found: mass {est[0]:.3f} +- {std[0]:.3f} kg "
                                  "(not above three standard deviations)")
    ixx, iyy, izz, ixy, ixz, iyz = est[4:]
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    inertia_std = np.sqrt(std[4:] ** 2 + INERTIA_MODEL_ERROR ** 2)
    identified = bool(np.max(np.abs(np.linalg.eigvalsh(inertia))) > 3.0 * np.max(inertia_std))
    return LoadEstimate(mass=float(est[0]), mass_std=float(std[0]), cog=est[1:4].copy(),
                        cog_std=std[1:4].copy(), inertia=inertia if identified else None,
                        inertia_std=inertia_std, residual_rms=rms, samples=int(keep.any(axis=1).sum()))
