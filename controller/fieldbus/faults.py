"""Fault injection for tests and training: lost, late and missing frames, faulty drives.

One :class:`FaultInjector` serves the master and the emulated drives of a channel (both
networks consult it when they send), so a test arms faults in one place. Random choices come
from a seeded generator and happen in send order, so a lockstep run with the same seed
injects the same faults into the same frames.
"""

from __future__ import annotations

import math
import random
import threading
from dataclasses import dataclass

DRIVE_FAULTS = {
    "encoder": 0x7305,          # incremental encoder 1 fault
    "overcurrent": 0x2310,      # continuous over-current
    "following_error": None,    # the axis is blocked mechanically: the drive finds 0x8611 itself
    "brake": None,              # its holding brake does not hold (dynamics plant): the arm sags
                                # with the servo off and the drive reports EMCY 0xFF10
    "collision": None,          # from the next SYNC a 50 N force at the TCP against its motion
                                # (dynamics plant; the axis number is not used)
}
#: [N] an injected collision's force unless told, and the largest one.
COLLISION_FORCE = 50.0
MAX_COLLISION_FORCE = 2000.0
INJECT_KINDS = ("following_error", "encoder", "overcurrent", "brake", "collision", "silence", "heartbeat")


@dataclass
class _FrameRule:
    share: float
    cob_ids: frozenset[int] | None
    periods: int = 0            # 0: drop; >0: delay by that many periods

    def matches(self, cob_id: int) -> bool:
        return self.cob_ids is None or cob_id in self.cob_ids


class FaultInjector:
    """Faults armed for a channel.

    Parameters
    ----------
    seed : int
        Seed of the generator that picks which frames a share applies to.
    """

    def __init__(self, seed: int = 0):
        self._lock = threading.Lock()
        self._rng = random.Random(seed)
        self._rules: list[_FrameRule] = []
        self._silent: set[int] = set()
        self._drive_faults: list[tuple[int, str]] = []
        self.sync_jitter = 0.0
        self.active = False
        #: Counts :meth:`clear` calls: the drives then also remove what was injected into the
        #: plant (a collision's force, a failed brake).
        self.generation = 0
        #: The next injected collision: ``(point, force, direction)``, the point (3,) [m] in the
        #: flange frame where it meets the arm (None: the robot file's TCP), the force [N] and
        #: its direction (3,) in world axes (None: against the TCP's motion, down when it stands)
        self.collision = (None, COLLISION_FORCE, None)

    # --- arming ----------------------------------------------------------------------------

    def drop(self, share: float, cob_ids=None) -> None:
        """Lose ``share`` (0..1) of the frames with these COB-IDs (every frame if None)."""
        self._add(_FrameRule(self._share(share), self._ids(cob_ids)))

    def delay(self, share: float, periods: int = 1, cob_ids=None) -> None:
        """Hold back ``share`` of the matching frames by ``periods`` cycles (>= 1)."""
        if int(periods) < 1:
            raise ValueError(f"delay periods must be at least 1, got {periods}")
        self._add(_FrameRule(self._share(share), self._ids(cob_ids), int(periods)))

    def silence(self, axis: int, on: bool = True) -> None:
        """Node ``axis`` sends nothing at all (as with a broken transmit line) while on."""
        with self._lock:
            (self._silent.add if on else self._silent.discard)(self._axis(axis))
            self._update()

    def drive_fault(self, axis: int, kind: str) -> None:
        """Make drive ``axis`` fail at its next SYNC: ``"encoder"`` (EMCY 0x7305),
        ``"overcurrent"`` (0x2310), ``"following_error"`` (the axis blocks; 0x8611 follows) or
        ``"brake"`` (its holding brake fails) or ``"collision"`` (a 50 N force at the TCP against
        the motion from the next SYNC on); the last two on the dynamics plant only."""
        if kind not in DRIVE_FAULTS:
            raise ValueError(f"unknown drive fault {kind!r}; expected one of {', '.join(DRIVE_FAULTS)}")
        with self._lock:
            if kind == "collision":        # the plain one: at the robot file's TCP, 50 N
                self.collision = (None, COLLISION_FORCE, None)
            self._drive_faults.append((self._axis(axis), kind))
            self._update()

    def collide(self, point=None, force: float = 50.0, direction=None) -> None:
        """An obstacle from the next SYNC (dynamics plant): ``force`` [N] (0 to
        :data:`MAX_COLLISION_FORCE`) at ``point`` (3,) [m] of the flange frame (the active tool's
        tip; None: the robot file's TCP), along ``direction`` (3,) in world axes (None: against
        the TCP's motion, straight down when it stands)."""
        force = float(force)
        if not (math.isfinite(force) and 0.0 <= force <= MAX_COLLISION_FORCE):
            raise ValueError(f"a collision's force must be 0 to {MAX_COLLISION_FORCE:g} N, got {force!r}")
        if point is not None:
            if len(point) != 3:
                raise ValueError("a collision's point is 3 numbers [m] in the flange frame")
            point = [float(x) for x in point]
            if not all(map(math.isfinite, point)) or max(map(abs, point)) > 2.0:
                raise ValueError("a collision's point is 3 finite numbers [m] within 2 m of the flange")
        if direction is not None:
            if len(direction) != 3:
                raise ValueError(f"a collision's direction is 3 numbers (world x, y, z), got {len(direction)}")
            direction = [float(x) for x in direction]
            norm = math.sqrt(sum(x * x for x in direction))
            if not (math.isfinite(norm) and norm > 1e-9):
                raise ValueError("a collision's direction is 3 finite numbers, not all zero")
            direction = [x / norm for x in direction]
        with self._lock:
            self.collision = (point, force, direction)
            self._drive_faults.append((1, "collision"))
            self._update()

    def jitter_sync(self, std: float) -> None:
        """Delay each SYNC by a random |N(0, std)| seconds [s] (0 switches it off)."""
        if std < 0:
            raise ValueError(f"jitter must be >= 0 s, got {std}")
        with self._lock:
            self.sync_jitter = float(std)
            self._update()

    def inject(self, axis: int, kind: str) -> None:
        """The runtime's fault kinds: following_error, encoder, overcurrent, brake, collision,
        silence, heartbeat."""
        if kind == "silence":
            self.silence(axis)
        elif kind == "heartbeat":
            self.drop(1.0, cob_ids=[0x700 + self._axis(axis)])
        elif kind in DRIVE_FAULTS:
            self.drive_fault(axis, kind)
        else:
            raise ValueError(f"unknown fault kind {kind!r}; expected one of {', '.join(INJECT_KINDS)}")

    def clear(self) -> None:
        """Disarm every fault (drives already in FAULT stay there until reset)."""
        with self._lock:
            self.collision = (None, COLLISION_FORCE, None)
            self._rules.clear()
            self._silent.clear()
            self._drive_faults.clear()
            self.sync_jitter = 0.0
            self.generation += 1
            self._update()

    # --- consulted by the networks ------------------------------------------------------------

    def verdict(self, cob_id: int) -> int:
        """-1: drop the frame; 0: send it now; k > 0: send it k periods later."""
        for rule in self._rules:
            if rule.matches(cob_id) and (rule.share >= 1.0 or self._rng.random() < rule.share):
                return -1 if rule.periods == 0 else rule.periods
        return 0

    def silent(self, axis: int) -> bool:
        """Node ``axis`` is silenced (its own network drops what it sends)."""
        return axis in self._silent

    def take_drive_faults(self) -> list[tuple[int, str]]:
        """The drive faults armed since the last call (the drives take them at SYNC)."""
        with self._lock:
            taken, self._drive_faults = self._drive_faults, []
            self._update()
            return taken

    def sync_delay(self) -> float:
        """This SYNC's extra delay [s]."""
        return abs(self._rng.gauss(0.0, self.sync_jitter)) if self.sync_jitter > 0 else 0.0

    # --- helpers ---------------------------------------------------------------------------

    def _add(self, rule: _FrameRule) -> None:
        with self._lock:
            self._rules.append(rule)
            self._update()

    def _update(self) -> None:
        self.active = bool(self._rules or self._silent or self._drive_faults or self.sync_jitter)

    @staticmethod
    def _share(share: float) -> float:
        if not 0.0 <= share <= 1.0:
            raise ValueError(f"share must be within 0..1, got {share}")
        return float(share)

    @staticmethod
    def _ids(cob_ids) -> frozenset[int] | None:
        return None if cob_ids is None else frozenset(int(c) for c in cob_ids)

    @staticmethod
    def _axis(axis: int) -> int:
        if not 1 <= int(axis) <= 127:
            raise ValueError(f"axis/node must be 1..127, got {axis}")
        return int(axis)
