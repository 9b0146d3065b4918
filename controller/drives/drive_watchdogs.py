"""The drive's watchdogs: SYNC loss, RPDO loss, life guarding, and when its heartbeat is due.

One part of an :class:`~controller.drives.emulated_drive.EmulatedDrive`. Every watch is kept as a
deadline (the time by which the next SYNC, RPDO or guarding request must come), so the drive set
asks :meth:`Watchdogs.due` when to look next instead of polling:

- SYNC loss (0x2010 periods, cyclic modes only, enabled): EMCY 0x8700;
- RPDO loss (0x2010 SYNCs without an RPDO, cyclic modes, enabled): EMCY 0x8250;
- life guarding (the master's guarding requests stop for 0x100C x 0x100D ms): EMCY 0x8130.
"""

from __future__ import annotations

from controller.fieldbus import cia402 as sm

SYNC_LOST = 0x8700
RPDO_LOST = 0x8250
CYCLIC_MODES = (8, 9, 10)   # CSP, CSV, CST: they need a set-point every SYNC


class Watchdogs:
    """The deadlines of one drive's communication watches and its heartbeat."""

    def __init__(self, node):
        self.node = node
        self.last_sync: float | None = None
        self.syncs_without_rpdo = 0
        self.last_guard: float | None = None
        self.guard_toggle = 0
        self.next_heartbeat: float | None = None
        self.heartbeat_times: dict[int, float] = {}      # 0x1016: producer node -> time [s]
        self.heartbeat_deadlines: dict[int, float] = {}  # producer -> its next heartbeat's deadline
        self._heard: set[int] = set()                     # producers subscribed to

    def reset(self) -> None:
        """Power-up or reset communication: nothing watched yet."""
        self.last_sync = None
        self.syncs_without_rpdo = 0
        self.next_heartbeat = None
        self.heartbeat_times = {}
        self.heartbeat_deadlines = {}

    def reset_guarding(self) -> None:
        self.guard_toggle = 0
        self.last_guard = None

    def sync_deadline(self) -> float | None:
        """Enabled in a cyclic mode: the time by which the next SYNC must come (the SYNC-loss
        window 0x2010 after the last one), else None."""
        node = self.node
        if (node.power.state == sm.OPERATION_ENABLED and node.loss_periods and self.last_sync is not None
                and node.servo.mode in CYCLIC_MODES):
            return self.last_sync + (node.loss_periods + 0.5) * node.period
        return None

    def guard_deadline(self) -> float | None:
        """Guarded: the time by which the master's next guarding request must come (the life
        time 0x100C x 0x100D after the last one), else None."""
        if self.last_guard is None:
            return None
        node = self.node
        life = node.read_int(0x100C, 0) * node.read_int(0x100D, 0) / 1000.0
        return self.last_guard + life if life > 0 else None

    def due(self) -> float | None:
        """When :meth:`check` next has something to find if nothing arrives before (the life
        guarding's end, the SYNC-loss window's end) or the next heartbeat is due; None if none
        of them is pending."""
        due = [d for d in (self.guard_deadline(), self.sync_deadline()) if d is not None]
        due += self.heartbeat_deadlines.values()
        if self.node.heartbeat_time > 0 and self.next_heartbeat is not None:
            due.append(self.next_heartbeat)
        return min(due) if due else None

    def check(self, now: float) -> None:
        """Between SYNCs (any frame, or the realtime service tick): has SYNC stopped? Has the
        guarding master gone quiet for the life time 0x100C x 0x100D (EMCY 0x8130)?"""
        if self.last_guard is not None:            # (guarded at all: most masters are not)
            guard_due = self.guard_deadline()
            if guard_due is not None and now > guard_due:
                self.last_guard = None
                self.node.errors.communication_error(now)
        if self.heartbeat_deadlines:
            for producer, due in list(self.heartbeat_deadlines.items()):
                if now > due:                      # monitoring resumes at its next heartbeat
                    del self.heartbeat_deadlines[producer]
                    self.node.errors.communication_error(now)
        sync_due = self.sync_deadline()
        if sync_due is not None and now > sync_due:
            self.node.errors.fault(SYNC_LOST, now)

    def on_sync(self, now: float) -> None:
        """A SYNC: was it late (0x8700)? Then it is the last one seen."""
        node = self.node
        sync_due = self.sync_deadline()
        if sync_due is not None and now > sync_due:
            node.errors.fault(SYNC_LOST, now)
        self.last_sync = now

    def on_rpdos(self, received: bool, enabled: bool, now: float) -> None:
        """After a SYNC's RPDOs: count the SYNCs without one while a cyclic mode needs them."""
        node = self.node
        if received:
            self.syncs_without_rpdo = 0
        elif enabled and node.loss_periods and node.image.rpdo_codecs and node.servo.mode in CYCLIC_MODES:
            self.syncs_without_rpdo += 1
            if self.syncs_without_rpdo > node.loss_periods:
                node.errors.fault(RPDO_LOST, now)

    def consume_heartbeat(self, subindex: int, value: int) -> None:
        """A write to 0x1016:n (producer node id in bits 16-23, time [ms] in bits 0-15):
        watch that node's heartbeat from its next one on (time 0: not at all)."""
        node = self.node
        self.heartbeat_times = {}
        for sub in node.object_dictionary[0x1016].subindices:
            if sub == 0:
                continue
            entry = value if sub == subindex else node.read_int(0x1016, sub)
            producer, ms = (entry >> 16) & 0x7F, entry & 0xFFFF
            if producer and ms:
                self.heartbeat_times[producer] = ms / 1000.0
                if node.network is not None and producer not in self._heard:
                    self._heard.add(producer)
                    node.network.subscribe(0x700 + producer, self.on_heartbeat)
        self.heartbeat_deadlines = {p: d for p, d in self.heartbeat_deadlines.items() if p in self.heartbeat_times}

    def on_heartbeat(self, can_id: int, data, timestamp: float) -> None:
        time = self.heartbeat_times.get(can_id - 0x700)
        if time is not None and len(data) == 1:
            self.heartbeat_deadlines[can_id - 0x700] = timestamp + time

    def on_guard_request(self, timestamp: float) -> int:
        """A node guarding request: note it, and the toggle bit of this answer."""
        self.last_guard = timestamp
        toggle = self.guard_toggle
        self.guard_toggle ^= 0x80
        return toggle
