"""Rotations as pure numpy: RPY angles, rotation matrices, unit quaternions, poses.

Conventions (docs/robot.md, Formula 18 and 22):

- RPY is Z-Y-X: ``R = Rot(z, rz) @ Rot(y, ry) @ Rot(x, rx)``; angles in radians.
- Quaternions are ``(s, a, b, c)`` = ``s + a i + b j + c k``, scalar first, unit norm.
- A pose vector is ``(x, y, z, rx, ry, rz)`` in metres and radians; a pose matrix is (4, 4).

Every function takes one item or a stack of N (leading axis) and returns the same leading shape.
"""

from __future__ import annotations

import numpy as np

from controller.motion.rows import row_norm

_GIMBAL_EPS = 1e-9


def _check_last(name: str, arr: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(arr, dtype=float)
    if arr.shape[arr.ndim - len(shape):] != shape or arr.ndim > len(shape) + 1:
        want = "(" + ", ".join(map(str, shape)) + ")"
        want_n = "(N, " + ", ".join(map(str, shape)) + ")"
        raise ValueError(f"{name} must have shape {want} or {want_n}, got {arr.shape}")
    return arr


def rpy_to_matrix(rpy: np.ndarray) -> np.ndarray:
    """Z-Y-X roll-pitch-yaw angles to rotation matrices.

    Parameters
    ----------
    rpy : array_like, shape (3,) or (N, 3)
        ``(rx, ry, rz)`` in radians.

    Returns
    -------
    ndarray, shape (3, 3) or (N, 3, 3)
    """
    rpy = _check_last("rpy", rpy, (3,))
    cx, cy, cz = np.cos(rpy[..., 0]), np.cos(rpy[..., 1]), np.cos(rpy[..., 2])
    sx, sy, sz = np.sin(rpy[..., 0]), np.sin(rpy[..., 1]), np.sin(rpy[..., 2])
    R = np.empty(rpy.shape[:-1] + (3, 3))
    R[..., 0, 0] = cz * cy
    R[..., 0, 1] = cz * sy * sx - sz * cx
    R[..., 0, 2] = cz * sy * cx + sz * sx
    R[..., 1, 0] = sz * cy
    R[..., 1, 1] = sz * sy * sx + cz * cx
    R[..., 1, 2] = sz * sy * cx - cz * sx
    R[..., 2, 0] = -sy
    R[..., 2, 1] = cy * sx
    R[..., 2, 2] = cy * cx
    return R


def matrix_to_rpy(R: np.ndarray) -> np.ndarray:
    """Rotation matrices to Z-Y-X angles ``(rx, ry, rz)`` in radians, ry in [-pi/2, pi/2].

    At gimbal lock (ry = +-90 deg) only ``rx - rz`` (or ``rx + rz``) is defined; rx is then
    set to 0 and rz carries the whole rotation about the vertical.
    """
    R = _check_last("R", R, (3, 3))
    sy = -R[..., 2, 0]
    cy = np.hypot(R[..., 0, 0], R[..., 1, 0])
    ry = np.arctan2(sy, cy)  # arcsin would lose precision near +-90 deg
    regular = cy > _GIMBAL_EPS
    rx = np.where(regular, np.arctan2(R[..., 2, 1], R[..., 2, 2]), 0.0)
    rz_regular = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    # Gimbal lock: R = Rz(rz) Ry(+-90) with rx = 0 gives R[0,1] = -sin rz, R[1,1] = cos rz.
    rz_locked = np.arctan2(-R[..., 0, 1], R[..., 1, 1])
    rz = np.where(regular, rz_regular, rz_locked)
    ry = np.where(regular, ry, np.sign(sy) * np.pi / 2)
    return np.stack([rx, ry, rz], axis=-1)


def matrix_to_quaternion(R: np.ndarray) -> np.ndarray:
    """Rotation matrices to unit quaternions ``(s, a, b, c)`` with s >= 0.

    Uses Shepperd's largest-diagonal branch, robust at 180 deg where Formula 30 divides by 0.

    Parameters
    ----------
    R : array_like, shape (3, 3) or (N, 3, 3)

    Returns
    -------
    ndarray, shape (4,) or (N, 4)
    """
    R = _check_last("R", R, (3, 3))
    flat = R.reshape(-1, 3, 3)
    tr = np.trace(flat, axis1=1, axis2=2)
    diag = np.stack([tr, flat[:, 0, 0], flat[:, 1, 1], flat[:, 2, 2]], axis=1)
    branch = np.argmax(diag, axis=1)
    q = np.empty((flat.shape[0], 4))
    m = flat
    for k in range(4):
        sel = branch == k
        if not np.any(sel):
            continue
        r = m[sel]
        if k == 0:
            t = np.sqrt(1.0 + tr[sel]) * 2.0
            q[sel] = np.stack([0.25 * t, (r[:, 2, 1] - r[:, 1, 2]) / t,
                               (r[:, 0, 2] - r[:, 2, 0]) / t, (r[:, 1, 0] - r[:, 0, 1]) / t], axis=1)
        elif k == 1:
            t = np.sqrt(1.0 + r[:, 0, 0] - r[:, 1, 1] - r[:, 2, 2]) * 2.0
            q[sel] = np.stack([(r[:, 2, 1] - r[:, 1, 2]) / t, 0.25 * t,
                               (r[:, 0, 1] + r[:, 1, 0]) / t, (r[:, 0, 2] + r[:, 2, 0]) / t], axis=1)
        elif k == 2:
            t = np.sqrt(1.0 - r[:, 0, 0] + r[:, 1, 1] - r[:, 2, 2]) * 2.0
            q[sel] = np.stack([(r[:, 0, 2] - r[:, 2, 0]) / t, (r[:, 0, 1] + r[:, 1, 0]) / t,
                               0.25 * t, (r[:, 1, 2] + r[:, 2, 1]) / t], axis=1)
        else:
            t = np.sqrt(1.0 - r[:, 0, 0] - r[:, 1, 1] + r[:, 2, 2]) * 2.0
            q[sel] = np.stack([(r[:, 1, 0] - r[:, 0, 1]) / t, (r[:, 0, 2] + r[:, 2, 0]) / t,
                               (r[:, 1, 2] + r[:, 2, 1]) / t, 0.25 * t], axis=1)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q *= np.where(q[:, :1] < 0, -1.0, 1.0)
    return q.reshape(R.shape[:-2] + (4,))


def quaternion_to_matrix(q: np.ndarray) -> np.ndarray:
    """Quaternions ``(s, a, b, c)`` (normalised here) to rotation matrices, (4,)|(N,4) → (3,3)|(N,3,3)."""
    q = _check_last("q", q, (4,))
    norm = row_norm(q, keepdims=True)
    if np.any(norm < 1e-12):
        raise ValueError("q has a zero quaternion, which is no rotation")
    s, a, b, c = np.moveaxis(q / norm, -1, 0)
    R = np.empty(q.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (b * b + c * c)
    R[..., 0, 1] = 2 * (a * b - s * c)
    R[..., 0, 2] = 2 * (a * c + s * b)
    R[..., 1, 0] = 2 * (a * b + s * c)
    R[..., 1, 1] = 1 - 2 * (a * a + c * c)
    R[..., 1, 2] = 2 * (b * c - s * a)
    R[..., 2, 0] = 2 * (a * c - s * b)
    R[..., 2, 1] = 2 * (b * c + s * a)
    R[..., 2, 2] = 1 - 2 * (a * a + b * b)
    return R


def quaternion_multiply(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Hamilton product ``q1 * q2`` (broadcasting over leading axes), shapes (..., 4)."""
    q1 = np.asarray(q1, dtype=float)
    q2 = np.asarray(q2, dtype=float)
    s1, a1, b1, c1 = np.moveaxis(q1, -1, 0)
    s2, a2, b2, c2 = np.moveaxis(q2, -1, 0)
    return np.stack([
        s1 * s2 - a1 * a2 - b1 * b2 - c1 * c2,
        s1 * a2 + a1 * s2 + b1 * c2 - c1 * b2,
        s1 * b2 - a1 * c2 + b1 * s2 + c1 * a2,
        s1 * c2 + a1 * b2 - b1 * a2 + c1 * s2,
    ], axis=-1)


def quaternion_conjugate(q: np.ndarray) -> np.ndarray:
    """``(s, -a, -b, -c)``: the inverse of a unit quaternion, shape (..., 4)."""
    q = np.asarray(q, dtype=float)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def rotation_angle(R1: np.ndarray, R2: np.ndarray) -> np.ndarray:
    """Angle [rad] of the rotation that takes R1 to R2, shapes (3,3)|(N,3,3) → () | (N,)."""
    R1 = _check_last("R1", R1, (3, 3))
    R2 = _check_last("R2", R2, (3, 3))
    rel = np.swapaxes(R1, -1, -2) @ R2
    cos = (np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0
    sin = np.linalg.norm(np.stack([rel[..., 2, 1] - rel[..., 1, 2], rel[..., 0, 2] - rel[..., 2, 0],
                                   rel[..., 1, 0] - rel[..., 0, 1]], axis=-1), axis=-1) / 2.0
    return np.arctan2(sin, np.clip(cos, -1.0, 1.0))


def pose_to_matrix(pose: np.ndarray) -> np.ndarray:
    """``(x, y, z, rx, ry, rz)`` [m, rad] to homogeneous transforms, (6,)|(N,6) → (4,4)|(N,4,4)."""
    pose = _check_last("pose", pose, (6,))
    T = np.zeros(pose.shape[:-1] + (4, 4))
    T[..., :3, :3] = rpy_to_matrix(pose[..., 3:])
    T[..., :3, 3] = pose[..., :3]
    T[..., 3, 3] = 1.0
    return T


def matrix_to_pose(T: np.ndarray) -> np.ndarray:
    """Homogeneous transforms to ``(x, y, z, rx, ry, rz)`` [m, rad], (4,4)|(N,4,4) → (6,)|(N,6)."""
    T = _check_last("T", T, (4, 4))
    return np.concatenate([T[..., :3, 3], matrix_to_rpy(T[..., :3, :3])], axis=-1)


# --- interpolation: Slerp (Formulas 34-43), Nlerp, derivatives, angular velocity ----------


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x)/x, exact and smooth through x = 0 (no division by a vanishing sine)."""
    return np.sinc(np.asarray(x) / np.pi)


def _unit(name: str, q: np.ndarray) -> np.ndarray:
    q = _check_last(name, q, (4,))
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ValueError(f"{name} has a zero quaternion, which is no rotation")
    return q / norm


def _shortest(q0: np.ndarray, q1: np.ndarray):
    """q0, q1 unit (..., 4) → (q1 flipped onto q0's hemisphere (Formula 41), half-angle θ in [0, π/2])."""
    dot = np.einsum("...i,...i->...", q0, q1)
    q1 = np.where((dot < 0)[..., None], -q1, q1)
    # θ from the chord, accurate for tiny angles where arccos(dot) loses half the digits
    theta = 2.0 * np.arctan2(np.linalg.norm(q1 - q0, axis=-1), np.linalg.norm(q1 + q0, axis=-1))
    return q1, theta


def _interp_args(q0, q1, h):
    q0 = _unit("q0", q0)
    q1 = _unit("q1", q1)
    h = np.asarray(h, dtype=float)
    if h.ndim > 1:
        raise ValueError(f"h must be a scalar or have shape (N,), got {h.shape}")
    if q0.ndim == 2 and q1.ndim == 2 and q0.shape != q1.shape:
        raise ValueError(f"q0 and q1 must have the same shape, got {q0.shape} and {q1.shape}")
    q1, theta = _shortest(q0, q1)
    return q0, q1, theta, h


def quaternion_distance(q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Rotation angle [rad] in [0, π] from q0 to q1 on the shortest arc, (4,)|(N,4) → ()|(N,).

    This is ``2 θ`` where θ is the paper's angle between the quaternions (``cos θ = |q0·q1|``).
    """
    _, theta = _shortest(_unit("q0", q0), _unit("q1", q1))
    return 2.0 * theta


def slerp(q0: np.ndarray, q1: np.ndarray, h) -> np.ndarray:
    """Spherical linear interpolation on the shortest arc (Formulas 40-41).

    ``slerp = sin((1-h)θ)/sin θ q0 + sin(hθ)/sin θ q1'`` with ``q1' = ±q1`` on q0's hemisphere.
    The weights are written as ``(1-h) sinc((1-h)θ) / sinc θ`` and ``h sinc(hθ) / sinc θ``, which
    are exact for every θ in [0, π/2] (the shortest arc keeps θ there): no fallback branch, no
    NaN at θ = 0 (identical or antipodal quaternions) and none at a 180° rotation.

    Parameters
    ----------
    q0, q1 : array_like, shape (4,) or (N, 4)
        Unit quaternions ``(s, a, b, c)`` (normalised here).
    h : float or array_like (N,)
        Interpolation parameter, 0 at q0 and 1 at q1 (values outside extrapolate on the arc).

    Returns
    -------
    ndarray, shape (4,) for one pair and scalar h, else (N, 4); unit norm;
    exactly q0 at h = 0 and exactly q1' at h = 1.
    """
    q0, q1, theta, h = _interp_args(q0, q1, h)
    h_ = h[..., None] if h.ndim else h
    th = theta[..., None]
    w0 = (1.0 - h_) * _sinc((1.0 - h_) * th) / _sinc(th)
    w1 = h_ * _sinc(h_ * th) / _sinc(th)
    q = w0 * q0 + w1 * q1
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q = np.where(np.asarray(h_ == 0.0), q0 * np.ones_like(q), q)
    return np.where(np.asarray(h_ == 1.0), q1 * np.ones_like(q), q)


def nlerp(q0: np.ndarray, q1: np.ndarray, h) -> np.ndarray:
    """Normalised linear interpolation on the shortest arc: ``normalise((1-h) q0 + h q1')``.

    Cheaper than Slerp and close to it for small angles (same path, same endpoints), but its
    angular speed is not constant (it is fastest mid-way). Shapes as :func:`slerp`.
    """
    q0, q1, _, h = _interp_args(q0, q1, h)
    h_ = h[..., None] if h.ndim else h
    q = (1.0 - h_) * q0 + h_ * q1
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _log_axis(q0: np.ndarray, q1: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``log(q0* q1') = (0, θ n)`` as a pure quaternion (..., 4), exact as θ → 0."""
    rel = quaternion_multiply(quaternion_conjugate(q0), q1)
    out = rel.copy()
    out[..., 0] = 0.0
    out[..., 1:] = rel[..., 1:] / _sinc(theta)[..., None]
    return out


def slerp_derivatives(q0: np.ndarray, q1: np.ndarray, h, order: int = 2) -> np.ndarray:
    """Slerp and its derivatives with respect to h up to ``order`` (Formulas 42-43).

    With ``q(h) = q0 (q0* q1')^h`` and ``L = log(q0* q1') = (0, θ n)``:
    ``d^k q / dh^k = q(h) L^k``, so ``dq/dh = q L`` and ``d²q/dh² = -θ² q``.
    (The paper's Formula 43 prints the sign of its second term wrong in the first case; the
    closing identity ``d²/dh² Slerp = -θ² Slerp`` is right and is what this returns.)

    Returns
    -------
    ndarray, shape (order+1,) + slerp's output shape: ``out[k] = d^k q / dh^k``.
    """
    order = int(order)
    if order < 0:
        raise ValueError(f"order must be >= 0, got {order}")
    q0n, q1n, theta, h = _interp_args(q0, q1, h)
    q = slerp(q0, q1, h)
    L = _log_axis(q0n, q1n, theta)
    out = [q]
    power = None
    for _ in range(order):
        power = L if power is None else quaternion_multiply(power, L)
        out.append(quaternion_multiply(q, power))
    return np.stack(out)


def angular_velocity(q: np.ndarray, q_dot: np.ndarray, frame: str = "world") -> np.ndarray:
    """Angular velocity [rad/s] from a unit quaternion and its time derivative.

    ``ω_world = 2 vec(q̇ q*)``, ``ω_body = 2 vec(q* q̇)``. Shapes (4,)|(N,4) → (3,)|(N,3).
    """
    q = _check_last("q", q, (4,))
    q_dot = _check_last("q_dot", q_dot, (4,))
    if frame == "world":
        prod = quaternion_multiply(q_dot, quaternion_conjugate(q))
    elif frame == "body":
        prod = quaternion_multiply(quaternion_conjugate(q), q_dot)
    else:
        raise ValueError(f"frame must be 'world' or 'body', got {frame!r}")
    return 2.0 * prod[..., 1:]


def slerp_angular_velocity(q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """The constant world-frame angular velocity of Slerp per unit h [rad per unit h].

    Equals ``2 θ R(q0) n``: multiply by ``dh/dt`` for rad/s. Shapes (4,)|(N,4) → (3,)|(N,3).
    """
    q0n = _unit("q0", q0)
    q1n, theta = _shortest(q0n, _unit("q1", q1))
    L = _log_axis(q0n, q1n, theta)
    return 2.0 * quaternion_multiply(quaternion_multiply(q0n, L), quaternion_conjugate(q0n))[..., 1:]
