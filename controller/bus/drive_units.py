"""The master's unit boundary: setpoints in drive units out, feedback in SI units back.

What the caller hands :meth:`~controller.bus.master.CanopenMaster.cycle` (joint targets [rad],
feed-forward torques [N m at the joint]) is validated here, at the edge of the bus (finite,
shape (n,), fits INT32 / INT16), and turned into the RPDO's increments and per mille; what the
process image received (increments, per mille) comes back as one
:class:`~controller.bus.feedback.Feedback` in SI units. Kept apart from the cycle so that the
cycle reads as frames and states, and the arithmetic (tuned to few numpy calls: six numbers a
cycle cost more in calls than in arithmetic) sits in one place.
"""

from __future__ import annotations

import math
import operator

import numpy as np

from controller.bus.feedback import Feedback
from controller.bus.image import ProcessImage
from controller.fieldbus import cia402 as sm
from controller.fieldbus.scaling import INT32_MAX, INT32_MIN


class DriveUnits:
    """Conversions of ``n`` axes between SI units and the drives' units.

    Parameters
    ----------
    increments_per_rad : ndarray, shape (n,)
        Position scaling of each axis [increments/rad].
    rated_torque : ndarray, shape (n,)
        Rated motor torque of each axis [N m] (0x6076).
    gear_ratio : ndarray, shape (n,)
        Motor turns per joint turn.
    """

    def __init__(self, increments_per_rad: np.ndarray, rated_torque: np.ndarray, gear_ratio: np.ndarray):
        self.n = len(increments_per_rad)
        self._ipr = increments_per_rad
        self._rated = rated_torque
        #: 0x60B2 counts per N m at the joint: per mille of the rated motor torque, via the gear
        self._permille_per_nm = 1000.0 / (rated_torque * gear_ratio)
        self._no_offset = [0] * self.n
        # the divisors of the feedback rows (position, target, velocity: increments per rad;
        # torque and current: per mille), so that one array operation scales them all
        self._feedback_divisors = np.vstack([increments_per_rad] * 3 + [np.full(self.n, 1000.0)] * 2)
        # the last conversion of each kind, by its input's bytes: a standing arm sends the same
        # setpoint and feed-forward every cycle (the same bytes in give the same numbers out)
        self._last_increments: tuple[bytes, list[int]] | None = None
        self._last_offsets: tuple[bytes, list[int]] | None = None
        self._status: tuple | None = None       # the last statuswords, and their states
        self._states: tuple[str, ...] = ()

    def increments(self, q_target) -> list[int]:
        """Joint targets ``q_target`` (n,) [rad] as INT32 increments (a list of the caller's
        own); raises ValueError."""
        q = np.asarray(q_target, dtype=float)
        key = q.tobytes() if q.shape == (self.n,) else None
        last = self._last_increments
        if last is not None and key == last[0]:
            return list(last[1])
        # rounded as Python ints (half to even, as np.rint): six numbers, fewer numpy calls
        increments = (q * self._ipr).tolist() if q.shape == (self.n,) else None
        if increments is None or not all(map(math.isfinite, increments)):
            if increments is None or not np.isfinite(q).all():
                raise ValueError(f"q_target must be a finite ({self.n},) array of joint angles [rad], "
                                 f"got shape {q.shape}")
            raise ValueError(f"q_target {q} rad does not fit INT32 increments")
        increments = list(map(round, increments))
        if min(increments) < INT32_MIN or max(increments) > INT32_MAX:
            raise ValueError(f"q_target {q} rad does not fit INT32 increments")
        self._last_increments = (key, increments)
        return list(increments)

    def torque_offsets(self, torque_offset) -> list[int]:
        """``torque_offset`` (n,) [N m at the joint] as 0x60B2 per mille of the rated motor
        torque, clipped to INT16; ``None`` gives zeros. Raises ValueError."""
        if torque_offset is None:
            return self._no_offset
        tau = np.asarray(torque_offset, dtype=float)
        key = tau.tobytes() if tau.shape == (self.n,) else None
        last = self._last_offsets
        if last is not None and key == last[0]:
            return last[1]
        scaled = (tau * self._permille_per_nm).tolist() if tau.shape == (self.n,) else None
        if scaled is None or not all(map(math.isfinite, scaled)):
            if scaled is None or not np.isfinite(tau).all():
                raise ValueError(f"torque_offset must be a finite ({self.n},) array [N m], got shape {tau.shape}")
            scaled = [math.copysign(32767.0, x) if math.isinf(x) else x for x in scaled]  # beyond a float
        # clipped, then rounded half to even as Python ints: the same as rounding first (np.rint)
        # and clipping then, for the bounds are whole; six numbers, fewer numpy calls
        offsets = [round(-32768.0 if x < -32768.0 else 32767.0 if x > 32767.0 else x) for x in scaled]
        self._last_offsets = (key, offsets)
        return offsets

    def feedback(self, image: ProcessImage, sent_targets, time: float, cycle: int,
                 late: bool) -> tuple[Feedback, int]:
        """The cycle's :class:`Feedback` from the process image and the targets sent
        (increments), and how many of its TPDOs did not arrive."""
        # one array for the five rows (a numpy call each costs more than its arithmetic here)
        rows = np.array((image.position, sent_targets, image.velocity, image.torque, image.current), dtype=float)
        rows[3] *= self._rated
        rows /= self._feedback_divisors
        position, target = rows[0], rows[1]
        status = tuple(image.status)
        if status != self._status:       # (the same statuswords: the same states, most cycles)
            self._status, self._states = status, tuple(map(sm.decode_state, status))
        fresh = list(map(operator.and_, image.fresh1, image.fresh2))
        return Feedback(
            time=time, cycle=cycle, target=target, position=position,
            velocity=rows[2], torque=rows[3], current=rows[4],
            following_error=target - position, statusword=status,
            state=self._states, fresh=np.array(fresh, dtype=bool),
            late=late), len(fresh) - sum(fresh)
