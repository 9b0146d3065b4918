"""The cell's composition root: the plant (emulated drives) or a real bus, and the master on it.

:func:`build_cell` is the one place that knows whether the drives are simulated. It builds the
six emulated CiA 402 drives with their fault injector on a virtual channel (or nothing, for a
real bus such as ``--interface socketcan --channel can0``), the CANopen master on the same
channel with its clock, boots and configures the drives, and hands back a :class:`Cell`. The
controller gets ``cell.master`` and, where the drives are simulated, ``cell.faults``; it never
sees the drives themselves.
"""

from controller.cell.root import DEFAULT_PLANT, PLANTS, Cell, build_cell

__all__ = ["DEFAULT_PLANT", "PLANTS", "Cell", "build_cell"]
