"""Numeric inverse kinematics on a Pinocchio model: damped least squares, warm-started.

For arms without a closed form (any Pinocchio model, e.g. a URDF someone brings) and to
cross-check the closed form. Each iteration is a damped Gauss-Newton step on the SE(3) log
error in the target frame, with Pinocchio's ``Jlog6`` so the step is exact to first order
(quadratic convergence near the solution), and a step-length cap for robustness far from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from controller.errors import IKError
from controller.robot.kinematics_closed import wrap_to_window

if TYPE_CHECKING:
    from controller.robot.model import RobotModel
    from controller.robot.pinocchio_model import PinocchioArm


@dataclass(frozen=True)
class NumericIKResult:
    """Outcome of :func:`solve_dls`.

    ``q`` (nq,) [rad] the last iterate; ``iterations`` Newton steps taken; ``converged`` whether
    ``error`` (the norm of the 6-vector SE(3) log error, m and rad mixed) fell below ``tol``.
    """

    q: np.ndarray
    iterations: int
    converged: bool
    error: float


def solve_dls(arm: "PinocchioArm", target: np.ndarray, q0: np.ndarray, *, frame_id: int | None = None,
              tol: float = 1e-12, max_iter: int = 100, damping: float = 1e-12,
              max_step: float = 0.5) -> NumericIKResult:
    """Damped least-squares IK of one frame of a Pinocchio model.

    Parameters
    ----------
    arm : PinocchioArm
        Model, data and frame ids.
    target : ndarray, shape (4, 4)
        Wanted ``world2frame`` [m].
    q0 : ndarray, shape (nq,)
        Warm start [rad] (e.g. the current joints).
    frame_id : int, optional
        The frame to place; the TCP frame by default.
    tol : float
        Convergence threshold on the log error's norm.
    max_iter : int
    damping : float
        Floor of the Levenberg damping ``lambda = damping + |e|^2`` added to ``J J^T``: large
        far from the solution (robust near singularities), vanishing near it (fast finish).
    max_step : float
        Largest joint step per iteration [rad].
    """
    target = np.asarray(target, dtype=float)
    if target.shape != (4, 4):
        raise ValueError(f"target must have shape (4, 4), got {target.shape}")
    model = arm.model
    data = model.createData()  # its own workspace: callers in several threads do not collide
    fid = arm.tcp_id if frame_id is None else frame_id
    oMdes = pin.SE3(target[:3, :3], target[:3, 3])
    q = np.array(q0, dtype=float)
    err_norm = math.inf
    for i in range(max_iter + 1):
        pin.framesForwardKinematics(model, data, q)
        iMd = data.oMf[fid].actInv(oMdes)
        err = pin.log6(iMd).vector
        err_norm = float(np.linalg.norm(err))
        if err_norm < tol:
            return NumericIKResult(q=q, iterations=i, converged=True, error=err_norm)
        if i == max_iter:
            break
        J = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL)
        J = -pin.Jlog6(iMd.inverse()) @ J
        lam = damping + err_norm ** 2
        v = -J.T @ np.linalg.solve(J @ J.T + lam * np.eye(6), err)
        step = float(np.max(np.abs(v)))
        if step > max_step:
            v *= max_step / step
        q = pin.integrate(model, q, v)
    return NumericIKResult(q=q, iterations=max_iter, converged=False, error=err_norm)


def solve_pose(robot: "RobotModel", T: np.ndarray, q_near: np.ndarray, tool: np.ndarray | None = None,
               **options) -> np.ndarray:
    """Numeric IK of a robot's TCP (or of the flange with another ``tool``), within limits.

    Returns (6,) [rad] with every joint wrapped nearest ``q_near`` by whole turns where that keeps
    it inside its limits; raises :class:`IKError` ``"no_convergence"`` or ``"joint_limit"``.
    """
    arm = robot.pinocchio
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"T must be a (4, 4) world2tcp pose, got shape {T.shape}")
    if tool is None:
        result = solve_dls(arm, T, q_near, **options)
    else:
        flange = T @ np.linalg.inv(robot._tool(tool))
        result = solve_dls(arm, flange, q_near, frame_id=arm.flange_id, **options)
    if not result.converged:
        raise IKError(f"numeric IK did not converge in {result.iterations} iterations from the "
                      f"given start (error {result.error:.3g}): the pose may be out of reach; "
                      "try a start closer to it", reason="no_convergence")
    lower, upper = robot.limits.lower, robot.limits.upper
    q = wrap_to_window(result.q, q_near)  # nearest q_near by whole turns, every joint
    for j in range(6):
        if q[j] < lower[j] - 1e-9 or q[j] > upper[j] + 1e-9:
            for shift in (2 * math.pi, -2 * math.pi):
                if lower[j] - 1e-9 <= q[j] + shift <= upper[j] + 1e-9:
                    q[j] += shift
                    break
            else:
                raise IKError(
                    f"numeric IK found a solution with {robot.joint_names[j]} = "
                    f"{math.degrees(q[j]):.2f} deg, outside its limits [{math.degrees(lower[j]):g}, "
                    f"{math.degrees(upper[j]):g}] deg; try another start", reason="joint_limit",
                    joint=j + 1)
    return q
