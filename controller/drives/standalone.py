"""The emulated drives alone, for someone else's master: ``controller drives`` and its Python API.

```python
from controller.drives.standalone import StandaloneDrives
with StandaloneDrives("sr4c", channel="my-test", on_event=print) as bench:
    ...   # your master on python-can interface "virtual", channel "my-test"
    bench.faults.silence(3)
```

Each NMT change (boot-up, pre-operational, operational, stopped) and each CiA 402 state change
of a drive is reported as an :class:`Event` to ``on_event`` (the command prints them); a bus
log (``.log`` candump, ``.asc``, ``.blf``) records every frame the drives receive and send.
"""

from __future__ import annotations

import re
import threading
from dataclasses import dataclass

from controller.fieldbus import EDS_PATH
from controller.drives.drive_set import DEFAULT_NODE_IDS, DriveSet
from controller.fieldbus.logs import BusLog
from controller.errors import BusConfigError

MAX_NODE_ID = 127


@dataclass(frozen=True)
class Event:
    """One change of a drive: ``what`` is ``"nmt"`` or ``"state"`` (CiA 402)."""

    time: float      # bus time [s] (wall clock unless a lockstep master runs the channel)
    node: int
    axis: int        # 1-based joint
    what: str
    old: str
    new: str

    def __str__(self) -> str:
        kind = "NMT" if self.what == "nmt" else "CiA 402"
        return f"{self.time:14.6f}  node {self.node} (axis {self.axis}): {kind} {self.old} -> {self.new}"


def parse_nodes(text: str) -> tuple[int, ...]:
    """``"1-6"``, ``"11-16"`` or ``"1,2,5-7"`` -> node ids, each 1..127, no repeats."""
    ids: list[int] = []
    for part in text.split(","):
        m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
        if m is None:
            raise BusConfigError(f"--nodes {text!r}: expected ids and ranges such as 1-6 or 1,2,5-7")
        lo = int(m.group(1))
        hi = int(m.group(2)) if m.group(2) else lo
        if not 1 <= lo <= hi <= MAX_NODE_ID:
            raise BusConfigError(f"--nodes {text!r}: {part.strip()} is not a range within 1..{MAX_NODE_ID}")
        ids.extend(range(lo, hi + 1))
    if len(set(ids)) != len(ids):
        raise BusConfigError(f"--nodes {text!r}: a node id appears twice")
    return tuple(ids)


class StandaloneDrives:
    """The robot's emulated drives on a bus of their own, reporting their changes.

    Parameters
    ----------
    robot : str or RobotModel
        Robot name or file (``"sr4c"``), or a loaded robot.
    node_ids : sequence of int
        One per joint (default 1..6).
    interface, channel :
        python-can interface (``"virtual"``, ``"socketcan"``...) and channel.
    bus_log : path or None
        Log every frame the drives send and receive.
    on_event : callable (Event) -> None or None
        Called from the drives' threads on every NMT and CiA 402 state change: keep it quick.
    **options
        More :func:`~controller.drives.drive_set.emulate_drives` options (``start_position``,
        ``parameter_dir``, ``bitrate``).
    """

    def __init__(self, robot="sr4c", node_ids=DEFAULT_NODE_IDS, interface: str = "virtual",
                 channel="drives", bus_log=None, on_event=None, **options):
        if isinstance(robot, str):
            from controller.robot import load_robot
            robot = load_robot(robot)
        node_ids = tuple(node_ids)
        if len(node_ids) != len(robot.joints):
            raise BusConfigError(f"{len(node_ids)} node ids given; {robot.name} needs one per joint "
                                 f"({len(robot.joints)}), e.g. --nodes 1-{len(robot.joints)}")
        self.robot = robot
        self.on_event = on_event
        self.events: list[Event] = []
        self._lock = threading.Lock()
        self.log = BusLog(bus_log, channel=str(channel) if interface != "virtual" else "can0") if bus_log else None
        try:
            self.drives = DriveSet(robot, interface, channel, node_ids=node_ids, observer=self._observe,
                                   taps=(self.log,) if self.log is not None else (), **options)
        except BaseException:
            if self.log is not None:
                self.log.close()
            raise

    def _observe(self, node, what: str, old: str, new: str) -> None:
        # (called from the drives' threads, possibly before DriveSet() has returned)
        event = Event(node.drive_set.network.bus_time, node.id, node.axis_index + 1, what, old, new)
        with self._lock:
            self.events.append(event)
        if self.on_event is not None:
            self.on_event(event)

    @property
    def faults(self):
        """The channel's :class:`~controller.fieldbus.faults.FaultInjector`."""
        return self.drives.faults

    @property
    def channel(self):
        return self.drives.channel

    @property
    def eds(self) -> str:
        """Path of the drives' EDS file (for ``canopen.RemoteNode(node_id, eds)``)."""
        return str(EDS_PATH)

    def __getitem__(self, axis: int):
        return self.drives[axis]

    def shutdown(self) -> None:
        """Stop the drives and close the log (idempotent)."""
        self.drives.shutdown()
        if self.log is not None:
            self.log.close()

    def __enter__(self) -> "StandaloneDrives":
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown()
