"""What the master watches itself, whatever the drives are configured to watch.

The drives supervise their own following error, SYNC and RPDOs; the master is the second line,
for a drive whose configuration another node changed (a widened or switched-off window, a
remapped PDO, a controlword written over SDO) and for drives that go quiet:

- a drive that leaves OPERATION ENABLED without being asked is never re-enabled behind the
  operator's back: it is told to stay disabled and an alarm names the axis and its state
  (0xFF20);
- a following error beyond :data:`MASTER_WINDOW_FACTOR` times the configured window for longer
  than the configured time-out raises 0x8611 from the master's side;
- an SDO write to a drive by another node raises 0xFF22, and the drive's mapping is read back
  before its next enable;
- a drive whose heartbeat stays away for the consumer time-out raises 0x8130;
- a drive whose cyclic feedback (TPDO 1 and 2, answering each SYNC) stays away for
  :data:`FEEDBACK_LOST_CYCLES` cycles raises 0xFF25 and has its power removed, whatever its
  heartbeat says (a realtime cycle that started late, with no time left to wait for them,
  does not count): a heartbeat is one frame any node can send (issue 25, item 11: a silenced
  axis whose heartbeat a third node spoofed ran unsupervised for 1.14 s, 65 deg off).

Each alarm is raised once per axis until the axis is reset.
"""

from __future__ import annotations

import math

import numpy as np

from controller.fieldbus import cia402 as sm
from controller.bus.alarm_book import AlarmBook
from controller.bus.feedback import DRIVE_LEFT_ENABLED, FOREIGN_SDO_WRITE, Alarm, Feedback, emcy_meaning
from controller.fieldbus.emcy import FEEDBACK_LOST

HEARTBEAT_LOST = 0x8130
#: Cycles in a row without an axis's TPDOs that make its feedback lost (12 ms at 4 ms).
FEEDBACK_LOST_CYCLES = 3
#: The master's own following-error window, as a multiple of the one it configures in the drives
#: (a little wider, so that it never pre-empts them).
MASTER_WINDOW_FACTOR = 1.5


class DriveSupervision:
    """The master's watch over ``n`` drives (see the module docstring).

    Parameters
    ----------
    alarms : AlarmBook
        Where the findings go.
    window : ndarray, shape (n,)
        The following-error window configured in the drives [rad].
    fe_cycles : int
        Cycles beyond the window that make a following error (the configured time-out).
    heartbeat_timeout : float
        [s] of silence that make a drive's heartbeat lost (0 or less: not watched).
    """

    def __init__(self, alarms: AlarmBook, window: np.ndarray, fe_cycles: int, heartbeat_timeout: float):
        n = len(window)
        self.alarms = alarms
        self.window = MASTER_WINDOW_FACTOR * np.asarray(window, dtype=float)
        self.fe_cycles = max(1, int(fe_cycles))
        self.heartbeat_timeout = heartbeat_timeout
        self._fe_count = np.zeros(n, dtype=int)
        self._supervised = [False] * n     # an alarm was raised for the axis: once until reset
        #: Per axis: another node wrote to the drive over SDO (its mapping is read back)
        self.touched = [False] * n
        self._heartbeat_seen: list[float | None] = [None] * n
        self._heartbeat_lost = [False] * n
        self._unanswered = [0] * n          # cycles in a row without the axis's TPDOs

    def enabling(self, axes) -> None:
        """Axes (1-based) about to be enabled: their supervision starts afresh."""
        for a in axes:
            self._supervised[a - 1] = False
            self._fe_count[a - 1] = 0

    def reset(self, axes) -> None:
        """Axes (1-based) reset: heartbeat monitoring restarts (a full time-out before a loss)."""
        for a in axes:
            self._heartbeat_lost[a - 1] = False
            self._heartbeat_seen[a - 1] = None
            self._unanswered[a - 1] = 0

    def restart_heartbeats(self) -> None:
        self._heartbeat_seen = [None] * len(self._heartbeat_seen)

    def foreign_sdo(self, axis: int, data: bytes, now: float) -> None:
        """An SDO request to drive ``axis`` from another node: a write is an alarm (it may change
        how the drive moves), and the mapping is read back before the next enable."""
        if len(data) < 4 or data[0] >> 5 != 1:      # only "initiate download" (a write) matters
            return
        index, sub = data[1] | data[2] << 8, data[3]
        self.touched[axis - 1] = True
        self.alarms.raise_alarm(Alarm(axis, FOREIGN_SDO_WRITE, f"{emcy_meaning(FOREIGN_SDO_WRITE)} "
                                      f"(object 0x{index:04X}:{sub})", now, "master"))

    def after_cycle(self, wanted: list[str], before, fb: Feedback, now: float) -> None:
        """Compare what the drives did in this cycle with what the master asked (``wanted``, per
        axis; a drive that left on its own is set to stay disabled there)."""
        fresh, errors = fb.fresh.tolist(), fb.following_error.tolist()   # (plain values index faster)
        for i in range(len(wanted)):
            if fresh[i]:
                self._unanswered[i] = 0
            elif not fb.late and self._unanswered[i] < FEEDBACK_LOST_CYCLES:   # (a late cycle had no time)
                self._unanswered[i] += 1
                if self._unanswered[i] == FEEDBACK_LOST_CYCLES:
                    self._feedback_lost(i, wanted, now)
                    continue
            if self._supervised[i]:
                continue
            now_state = fb.state[i]
            if (wanted[i] == sm.OPERATION_ENABLED and before[i] == sm.OPERATION_ENABLED
                    and now_state != sm.OPERATION_ENABLED and not now_state.startswith("FAULT")):
                self._supervised[i] = True
                wanted[i] = sm.SWITCH_ON_DISABLED
                self.alarms.raise_alarm(Alarm(i + 1, DRIVE_LEFT_ENABLED,
                                              f"drive left OPERATION ENABLED for {now_state} without the "
                                              "master asking", now, "master"))
                continue
            if now_state == sm.OPERATION_ENABLED and fresh[i] and abs(errors[i]) > self.window[i]:
                self._fe_count[i] += 1
                if self._fe_count[i] >= self.fe_cycles:
                    self._supervised[i] = True
                    self.alarms.raise_alarm(Alarm(i + 1, 0x8611, emcy_meaning(0x8611) +
                                                  f" (master: {math.degrees(abs(errors[i])):.2f} deg, "
                                                  f"window {math.degrees(self.window[i]):.2f} deg)", now, "master"))
            else:
                self._fe_count[i] = 0

    def _feedback_lost(self, i: int, wanted: list[str], now: float) -> None:
        """Axis ``i + 1`` answered no SYNC for FEEDBACK_LOST_CYCLES cycles: the master cannot see
        it move, so it is not driven any more (power off, its brake closes) and an alarm says so."""
        self._supervised[i] = True
        wanted[i] = sm.SWITCH_ON_DISABLED
        self.alarms.raise_alarm(Alarm(i + 1, FEEDBACK_LOST, f"{emcy_meaning(FEEDBACK_LOST)} (no TPDO for "
                                      f"{FEEDBACK_LOST_CYCLES} cycles; its heartbeat does not count)", now, "master"))

    def check_heartbeats(self, bus_now: float, last_heard, now: float) -> None:
        """``last_heard`` (n,): the bus time of each drive's latest heartbeat (None: none yet)."""
        if self.heartbeat_timeout <= 0:
            return
        for i, heard in enumerate(last_heard):
            if self._heartbeat_seen[i] is None:
                self._heartbeat_seen[i] = bus_now  # monitoring starts with the first cycle
            if heard is not None and heard > self._heartbeat_seen[i]:
                self._heartbeat_seen[i] = heard
                self._heartbeat_lost[i] = False
            elif not self._heartbeat_lost[i] and bus_now - self._heartbeat_seen[i] > self.heartbeat_timeout:
                self._heartbeat_lost[i] = True
                self.alarms.raise_alarm(Alarm(i + 1, HEARTBEAT_LOST, emcy_meaning(HEARTBEAT_LOST), now, "master"))
