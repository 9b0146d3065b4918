"""What the CANopen master and the emulated drives share, and nothing else: the lower floor of both.

- the wire: :mod:`~controller.fieldbus.network` (buses, the stamped and counted canopen Network),
  :mod:`~controller.fieldbus.virtual_bus` (the cheaper virtual bus), :mod:`~controller.fieldbus.stamps`
  (timestamps a transport can represent), :mod:`~controller.fieldbus.busload` (bits per frame), :mod:`~controller.fieldbus.faults` (one
  fault injector both ends consult), :mod:`~controller.fieldbus.simulation` (the simulated side
  of a bus as a master sees it), :mod:`~controller.fieldbus.logs` (bus logs);
- the vocabulary: :mod:`~controller.fieldbus.cia402` (power states, statusword and controlword
  bits), :mod:`~controller.fieldbus.emcy` (EMCY codes), :mod:`~controller.fieldbus.scaling` (SI to
  drive units);
- the device description: :data:`EDS_PATH`, the drive's electronic data sheet, which the drives
  implement and the master configures against (as any master loads its drives' EDS).

``controller.bus`` (the master) and ``controller.drives`` (the emulated drives) both import this
package and never each other; ``controller.cell`` puts them together.
"""

from pathlib import Path

#: The SR4C drive's electronic data sheet (CiA 306): what the emulated drives implement and the
#: master configures against.
EDS_PATH = Path(__file__).with_name("sr4c_drive.eds")

__all__ = ["EDS_PATH"]
