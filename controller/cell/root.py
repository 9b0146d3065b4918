"""Building a cell: plant, bus and master (see the package docstring)."""

from __future__ import annotations

from dataclasses import dataclass, field

from controller.bus import CanopenMaster
from controller.drives.storage import cabinet_dir
from controller.drives import emulate_drives
from controller.drives.drive_set import PLANTS
from controller.fieldbus.faults import FaultInjector

#: Realtime only: the emulated drives share the CPU with everything else on this machine (a
#: desktop, not a realtime kernel), so they tolerate 100 ms without SYNC (25 periods of 4 ms)
#: before they fault, instead of 3 periods; a stall shorter than that shows as late cycles.
REALTIME_MASTER_OPTIONS = {"sync_timeout_periods": 25}


@dataclass
class Cell:
    """The master of the cell's bus, the plant behind it (None on a real bus), its period.

    A context manager; :meth:`shutdown` is idempotent and stops the master, then the plant.
    """

    master: CanopenMaster
    period: float
    plant: object | None = None
    faults: FaultInjector | None = None
    _closed: bool = field(default=False, repr=False)

    @property
    def simulated(self) -> bool:
        return self.plant is not None

    @property
    def physical(self) -> bool:
        """Whether the drives' torque is the arm's: a real bus, or the emulation's rigid-body
        dynamics (the inertia-only emulation has no gravity, friction or payload)."""
        return self.plant is None or self.plant.plant != "inertia"

    def shutdown(self) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            self.master.shutdown()
        finally:
            if self.plant is not None:
                self.plant.shutdown()

    def __enter__(self) -> "Cell":
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()


#: The plant of an emulated cell unless told otherwise: the arm's rigid-body dynamics (gravity,
#: friction, payload, holding brakes, hard stops; collision supervision means something). The
#: inertia-only plant (``plant="inertia"``: each axis a lone inertia) is about twice as cheap
#: per cycle and the comparison (docs/dynamics.md).
DEFAULT_PLANT = "dynamics"


def build_cell(robot, *, clock: str = "lockstep", period: float = 0.004, interface: str = "virtual",
               channel: str = "cell", bus_log=None, simulate_drives: bool | None = None,
               master_options: dict | None = None, drive_options: dict | None = None) -> Cell:
    """The cell of ``robot``: drives (simulated on ``virtual``), the master, booted and configured.

    ``simulate_drives`` defaults to True on the ``virtual`` interface and False on any other
    (a real bus brings its own drives). The emulated drives run :data:`DEFAULT_PLANT` unless
    ``drive_options`` says ``plant``.
    """
    if simulate_drives is None:
        simulate_drives = interface == "virtual"
    # The cell's own drives keep their stored parameters apart from `controller drives`, and the
    # master has them restore their factory values at boot: nothing stored carries over (issue 25)
    drive_options = {"plant": DEFAULT_PLANT, "parameter_dir": cabinet_dir(), **(drive_options or {})}
    plant = emulate_drives(robot, interface=interface, channel=channel, **drive_options) \
        if simulate_drives else None
    try:
        options = dict(REALTIME_MASTER_OPTIONS if clock == "realtime" else {})
        options["restore_factory"] = simulate_drives
        options.update(master_options or {})
        master = CanopenMaster(robot, interface=interface, channel=channel, clock=clock, period=period,
                               log=str(bus_log) if bus_log else None,
                               simulation=plant.simulation if plant is not None else None, **options)
        try:
            master.boot()
            master.configure()
        except BaseException:
            master.shutdown()
            raise
    except BaseException:
        if plant is not None:
            plant.shutdown()
        raise
    return Cell(master, float(period), plant, master.faults if plant is not None else None)
