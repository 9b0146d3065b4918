"""Bus load: how many bits each CAN frame takes on the wire, and what share of a bus a cycle uses.

A classic CAN data frame with an 11-bit identifier and ``n`` data bytes is ``47 + 8 n`` bits long
including the 3-bit interframe space (SOF 1, identifier 11, RTR 1, IDE 1, r0 1, DLC 4, data,
CRC 15, CRC delimiter 1, ACK 2, EOF 7, IFS 3); a 29-bit identifier adds 20. Bit stuffing (one
stuff bit after five equal bits) applies from SOF to the end of the CRC, ``34 + 8 n`` bits
(``54 + 8 n`` extended), and adds at most ``(stuffable - 1) // 4`` bits. We report both bounds:
nominal (no stuff bits) and worst case.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

DEFAULT_BITRATE = 1_000_000


class BusLoadWarning(UserWarning):
    """A configuration needs more than a real CAN bus carries."""


def frame_bits(dlc: int, extended: bool = False) -> tuple[int, int]:
    """(nominal, worst-case) bits of a data frame with ``dlc`` data bytes (0..8)."""
    if not 0 <= dlc <= 8:
        raise ValueError(f"classic CAN carries 0..8 data bytes, got {dlc}")
    nominal = (67 if extended else 47) + 8 * dlc
    stuffable = (54 if extended else 34) + 8 * dlc
    return nominal, nominal + (stuffable - 1) // 4


NOMINAL_BITS = tuple(frame_bits(n)[0] for n in range(9))
WORST_BITS = tuple(frame_bits(n)[1] for n in range(9))


@dataclass(frozen=True)
class LoadEstimate:
    """Predicted share of the bus one cycle takes (0..1 and beyond when overloaded)."""

    period: float
    bitrate: int
    frames_per_cycle: float
    nominal: float
    worst: float

    @property
    def fits(self) -> bool:
        """The worst case fits in one period."""
        return self.worst <= 1.0

    def describe(self) -> str:
        return (f"{self.frames_per_cycle:.1f} frames per {self.period * 1e3:g} ms cycle: "
                f"{100 * self.nominal:.0f}-{100 * self.worst:.0f}% of {self.bitrate / 1e6:g} Mbit/s")


def predict_load(n_axes: int, period: float, bitrate: int = DEFAULT_BITRATE,
                 rpdo_bytes: tuple[int, ...] = (6,), tpdo_bytes: tuple[int, ...] = (6, 6),
                 heartbeat_period: float = 0.0) -> LoadEstimate:
    """The load of the cyclic exchange: per axis its RPDOs and TPDOs, one SYNC, heartbeats.

    Parameters
    ----------
    n_axes : int
    period : float
        Interpolation (SYNC) period [s].
    bitrate : int
        [bit/s].
    rpdo_bytes, tpdo_bytes : tuple of int
        Data bytes of each PDO an axis receives / sends per cycle.
    heartbeat_period : float
        Drives' heartbeat producer time [s] (0: none).
    """
    if period <= 0:
        raise ValueError(f"period must be positive, got {period}")
    nominal = worst = 0
    frames = 1 + n_axes * (len(rpdo_bytes) + len(tpdo_bytes))
    nominal += NOMINAL_BITS[0]
    worst += WORST_BITS[0]
    for n in (*rpdo_bytes, *tpdo_bytes):
        nominal += n_axes * NOMINAL_BITS[n]
        worst += n_axes * WORST_BITS[n]
    if heartbeat_period > 0:
        share = n_axes * period / heartbeat_period
        frames += share
        nominal += share * NOMINAL_BITS[1]
        worst += share * WORST_BITS[1]
    capacity = period * bitrate
    return LoadEstimate(period, bitrate, frames, nominal / capacity, worst / capacity)


def shortest_period(n_axes: int, bitrate: int = DEFAULT_BITRATE, **kwargs) -> float:
    """The shortest whole-millisecond period whose worst-case load fits the bus."""
    for ms in range(1, 256):
        if predict_load(n_axes, ms * 1e-3, bitrate, **kwargs).fits:
            return ms * 1e-3
    return math.inf


def warn_if_overloaded(estimate: LoadEstimate, n_axes: int, **kwargs) -> str | None:
    """Issue a :class:`BusLoadWarning` (and return its text) if the estimate does not fit."""
    if estimate.worst <= 1.0:
        return None
    best = shortest_period(n_axes, estimate.bitrate, **kwargs)
    text = (f"bus overloaded: {n_axes} axes need {estimate.describe()}, more than a real CAN bus "
            f"carries; use a period of at least {best * 1e3:g} ms or fewer/shorter PDOs")
    warnings.warn(text, BusLoadWarning, stacklevel=3)
    return text
