"""Tool (TCP) calibration: the tool tip touches one fixed point from several orientations.

This is the method every vendor pendant ships (ABB "TCP (default orient.)", KUKA "XYZ 4-point",
FANUC "three point"): the operator brings the tool tip to one fixed, sharp reference point in the
cell from four or more clearly different orientations and records the flange pose each time.
With ``world2flange_i = (R_i, p_i)`` and the unknown tip ``t`` on the flange (the translation of
``flange2tcp``) and reference point ``P`` in the world, every touch says

    R_i t + p_i = P.

Least squares over all touches eliminates ``P`` (its estimate is the mean of the tips) and leaves

    (R_i - R_mean) t = -(p_i - p_mean),      i = 1..N,

a (3N, 3) linear system. Its smallest singular value tells how well the orientations pin ``t``
down: touches turned about one common axis leave ``t`` free along that axis, and similar
orientations amplify every touch error. :data:`MIN_SPREAD` is the warning threshold.

Optionally the tool's orientation follows from two more poses ("TCP and Z, X"): keeping the
orientation of the last touch, the operator moves the robot away from the reference point so
that the point lies on the tool's +Z axis, then (again from the last touch) on its +X axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller.motion.rotations import rotation_angle
from controller.teach.checks import one_pose, stack_of_poses

#: Warning threshold of the orientation spread: the smallest singular value of the stacked
#: rotation differences ``R_i - R_mean`` divided by ``sqrt(N)``. Four touches tilted by an angle
#: ``a`` about different axes give about ``a / 2`` (a in radians), so 0.25 asks for tilts of about
#: 30 deg, what vendors recommend. A touch error ``e`` moves the solved tip by up to about
#: ``e / (spread * sqrt(N))``: below the threshold, more than twice the touch error with N = 4.
MIN_SPREAD = 0.25
#: Below this spread the touches leave the tip undetermined along some axis (they turn about
#: one axis only, or hardly at all): no tip is solved. A touch error ``e`` would move the tip by
#: more than ``e / (0.005 * 2)``, 100 times the touch error with four touches (tilts under
#: about half a degree).
MIN_DETERMINED_SPREAD = 0.005
#: Least distance [m] of the Z and X elongator poses from the last touch.
MIN_ELONGATION = 0.010
#: Largest rotation [rad] between the last touch and the Z / X elongator poses: they must keep
#: the orientation (the robot is moved linearly there).
MAX_ELONGATOR_TURN = np.radians(0.5)


@dataclass(frozen=True)
class TcpCalibration:
    """The result of a TCP calibration.

    Attributes
    ----------
    flange2tcp : ndarray, shape (4, 4)
        The tool [m]: the solved tip, and the orientation (identity unless "TCP and Z, X" gave
        one).
    reference : ndarray, shape (3,)
        The fixed reference point in the world [m].
    errors : ndarray, shape (N,)
        Distance [m] of each touch's tip (``world2flange_i @ flange2tcp``) from ``reference``.
    tip_sigma : ndarray, shape (3,)
        Standard deviation [m] of the solved tip along the flange's x, y, z, from the fit: the
        touches' scatter (the residual over its 3N - 6 degrees of freedom) through the geometry
        of the orientations, ``sigma^2 (D^T D)^-1``. The residual distances ``errors`` understate
        the real touch error (the fit absorbs part of it); this is the uncertainty of the TCP.
    spread : float
        Smallest singular value of the stacked rotation differences over ``sqrt(N)`` (see
        :data:`MIN_SPREAD`).
    condition : float
        Condition number of the stacked rotation differences (inf when singular).
    orthogonality : float or None
        With "TCP and Z, X": how far [rad] the measured X direction was from perpendicular to Z
        (it is made perpendicular); None otherwise.
    warning : str or None
        Why the result should not be trusted (None when the orientations are spread enough).
    """

    flange2tcp: np.ndarray
    reference: np.ndarray
    errors: np.ndarray
    tip_sigma: np.ndarray
    spread: float
    condition: float
    orthogonality: float | None = None
    warning: str | None = None

    @property
    def warn(self) -> bool:
        """True when the orientations were too alike to trust the result."""
        return self.warning is not None

    @property
    def tip_uncertainty_mm(self) -> float:
        """The tip's standard uncertainty [mm]: the root sum of squares of ``tip_sigma``."""
        return float(np.linalg.norm(self.tip_sigma)) * 1e3

    @property
    def mean_error_mm(self) -> float:
        return float(np.mean(self.errors)) * 1e3

    @property
    def max_error_mm(self) -> float:
        return float(np.max(self.errors)) * 1e3

    def summary(self) -> str:
        """One line for people: the tip in mm and the errors in mm (and the warning)."""
        x, y, z = self.flange2tcp[:3, 3] * 1e3
        text = (f"TCP x={x:.3f} y={y:.3f} z={z:.3f} mm from {len(self.errors)} touches: "
                f"mean error {self.mean_error_mm:.3f} mm, max {self.max_error_mm:.3f} mm; "
                f"TCP uncertainty {self.tip_uncertainty_mm:.3f} mm (1 sigma)")
        return text + (f"; warning: {self.warning}" if self.warning else "")


def calibrate_tcp(world2flange, world2flange_z=None, world2flange_x=None) -> TcpCalibration:
    """Solve the tool tip from N >= 4 flange poses that touch one fixed point.

    Parameters
    ----------
    world2flange : array_like, shape (N, 4, 4)
        Flange poses [m] of the touches, 4 <= N <= 1000.
    world2flange_z, world2flange_x : array_like, shape (4, 4), optional
        "TCP and Z, X": poses with the orientation of the last touch, moved away from it so that
        the reference point lies on the tool's +Z axis, and on its +X axis. Both or neither.

    Returns
    -------
    TcpCalibration
        ``flange2tcp`` with the solved translation (and orientation), the reference point, the
        per-touch errors [m] and the orientation-spread warning.

    Raises
    ------
    ValueError
        A bad shape or pose (naming the argument and its shape), fewer than 4 touches, only one
        of the two elongator poses, an elongator pose that turned or did not move away, touches
        whose orientations leave the tip undetermined (spread below
        :data:`MIN_DETERMINED_SPREAD`: turned about one axis only, or not at all).
    """
    T = stack_of_poses(world2flange, "world2flange", 4)
    if (world2flange_z is None) != (world2flange_x is None):
        raise ValueError("the TCP and Z, X method needs both world2flange_z and world2flange_x")
    R, p = T[:, :3, :3], T[:, :3, 3]
    n = len(T)
    D = (R - R.mean(axis=0)).reshape(3 * n, 3)
    b = -(p - p.mean(axis=0)).reshape(3 * n)
    sv = np.linalg.svd(D, compute_uv=False)
    spread = float(sv[-1]) / np.sqrt(n)
    condition = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    if spread < MIN_DETERMINED_SPREAD:
        raise ValueError(f"the touches leave the tool tip undetermined (orientation spread {spread:.4f} "
                         f"< {MIN_DETERMINED_SPREAD}): they turn about one axis only, or hardly at all; "
                         "touch the point again with the tool tilted about different axes (about 30 deg "
                         "or more)")
    tip, *_ = np.linalg.lstsq(D, b, rcond=None)
    residual = D @ tip - b
    dof = 3 * n - 6                      # 3N equations, the tip and the reference point unknown
    sigma2 = float(residual @ residual) / dof
    tip_sigma = np.sqrt(np.clip(np.diag(np.linalg.inv(D.T @ D)) * sigma2, 0.0, None))
    tips = np.einsum("nij,j->ni", R, tip) + p
    reference = tips.mean(axis=0)
    errors = np.linalg.norm(tips - reference, axis=1)
    warning = None
    if spread < MIN_SPREAD:
        warning = (f"the orientations are too alike (spread {spread:.3f} < {MIN_SPREAD}): "
                   "touch the point again with the tool tilted clearly differently, about "
                   "different axes (about 30 deg or more)")
    flange2tcp = np.eye(4)
    flange2tcp[:3, 3] = tip
    orthogonality = None
    if world2flange_z is not None:
        rot, orthogonality = _orientation(T[-1], one_pose(world2flange_z, "world2flange_z"),
                                          one_pose(world2flange_x, "world2flange_x"))
        flange2tcp[:3, :3] = rot
    return TcpCalibration(flange2tcp, reference, errors, tip_sigma, spread, condition, orthogonality,
                          warning)


def _orientation(last: np.ndarray, at_z: np.ndarray, at_x: np.ndarray
                 ) -> tuple[np.ndarray, float]:
    """``flange2tcp`` rotation (3, 3) from the elongator poses, and the X-Z orthogonality [rad]."""
    axes = []
    for name, pose in (("world2flange_z", at_z), ("world2flange_x", at_x)):
        turn = float(rotation_angle(last[:3, :3], pose[:3, :3]))
        if turn > MAX_ELONGATOR_TURN:
            raise ValueError(f"{name} is turned {np.degrees(turn):.2f} deg from the last touch: "
                             "keep the orientation and move the robot linearly")
        away = last[:3, 3] - pose[:3, 3]     # the reference point ahead of the tool, on the axis
        length = float(np.linalg.norm(away))
        if length < MIN_ELONGATION:
            raise ValueError(f"{name} is only {length * 1e3:.1f} mm from the last touch: move at "
                             f"least {MIN_ELONGATION * 1e3:g} mm away along the axis")
        axes.append(away / length)
    z, x = axes
    orthogonality = abs(np.pi / 2 - float(np.arccos(np.clip(z @ x, -1.0, 1.0))))
    x = x - (x @ z) * z
    if np.linalg.norm(x) < 1e-3:
        raise ValueError("the X direction is along the Z direction: move the robot along the "
                         "tool's X axis for world2flange_x")
    x /= np.linalg.norm(x)
    world_rot = np.column_stack([x, np.cross(z, x), z])
    return last[:3, :3].T @ world_rot, orthogonality

