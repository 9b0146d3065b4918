"""The master's watch over the drives' NMT states, and bringing a node back after a change.

Only the master commands NMT on the cell's bus. Another node's NMT command (stop,
pre-operational, reset) used to leave the cabinet blind: the drive stopped answering PDOs, and
``reset`` never recovered ("axis N stuck in OPERATION ENABLED...") because the master never
sent NMT start again (issue 25, item 10). Now:

- an NMT command on the bus that the master did not send is an alarm at once (0xFF23), however
  soon it is undone (a stop followed by a start 10 ms later is seen too);
- a heartbeat saying a configured node is not operational is an alarm (0xFF23), whoever caused
  it;
- :meth:`NmtWatch.recover` (called by the master's fault reset) brings every node that is not
  operational back: NMT pre-operational (a stopped node answers no SDO), its whole
  configuration written again (a reset node lost it), NMT start.
"""

from __future__ import annotations

from controller.bus.alarm_book import AlarmBook
from controller.bus.feedback import Alarm
from controller.fieldbus.emcy import FOREIGN_NMT, emcy_meaning

OPERATIONAL = 0x05
#: NMT states a heartbeat carries (CiA 301), by their code.
NMT_STATES = {0x00: "BOOT-UP", 0x04: "STOPPED", 0x05: "OPERATIONAL", 0x7F: "PRE-OPERATIONAL"}
#: NMT command specifiers (CiA 301), by their code.
NMT_COMMANDS = {0x01: "start", 0x02: "stop", 0x80: "enter pre-operational", 0x81: "reset node",
                0x82: "reset communication"}


class NmtWatch:
    """The NMT state of ``node_ids`` as their heartbeats tell it, and the alarms of changes."""

    def __init__(self, alarms: AlarmBook, node_ids):
        self.alarms = alarms
        self.node_ids = tuple(node_ids)
        #: per axis: the NMT state of its latest heartbeat (None: none since configuration)
        self.state: list[int | None] = [None] * len(self.node_ids)
        self._raised = [False] * len(self.node_ids)
        self.watching = False           # from configuration on

    def on_heartbeat(self, i: int, data: bytes, now: float) -> None:
        """A heartbeat (or boot-up) of axis ``i + 1`` (0-based ``i``)."""
        code = data[0] & 0x7F
        self.state[i] = code
        if self.watching and code != OPERATIONAL and not self._raised[i]:
            self._raise(i, f"node {self.node_ids[i]} is {NMT_STATES.get(code, hex(code))}, not OPERATIONAL", now)

    def on_command(self, data: bytes, now: float) -> None:
        """An NMT command frame the master received: it did not send it (a bus does not echo)."""
        if len(data) < 2:
            return
        what = NMT_COMMANDS.get(data[0], f"command 0x{data[0]:02X}")
        target = data[1]
        for i, node_id in enumerate(self.node_ids):
            if target in (0, node_id) and not self._raised[i]:
                self._raise(i, f"another node sent NMT {what} to node {target or 'all'}", now)

    def _raise(self, i: int, text: str, now: float) -> None:
        self._raised[i] = True
        self.alarms.raise_alarm(Alarm(i + 1, FOREIGN_NMT, f"{emcy_meaning(FOREIGN_NMT)}: {text}", now, "master"))

    def not_operational(self, axes) -> list[int]:
        """Of ``axes`` (1-based), those whose latest heartbeat was not OPERATIONAL."""
        return [a for a in axes if self.state[a - 1] not in (None, OPERATIONAL)]

    def recover(self, master, axes) -> list[int]:
        """Bring the nodes of ``axes`` that are not operational back (see the module
        docstring); returns the axes recovered. Runs SDO transfers: between cycles only."""
        from controller.bus.config import configure_axis

        lost = [a for a in axes if self._raised[a - 1] or self.state[a - 1] not in (None, OPERATIONAL)]
        for a in lost:
            node = master.nodes[a - 1]
            node.nmt.send_command(0x80)          # pre-operational: SDO works again
            master.settle(f"the NMT pre-operational of axis {a}")
            with master.sdo(a):
                configure_axis(node, a, master.robot.joints[a - 1], master.scalings[a - 1],
                               master.axis_configs[a - 1])
            node.nmt.send_command(0x01)
            master.settle(f"the NMT start of axis {a}")
            self.state[a - 1] = None
            master.supervision.touched[a - 1] = False
        for a in axes:
            self._raised[a - 1] = False
        return lost
