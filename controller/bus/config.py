"""The master's SDO configuration of one drive: checks, CiA 402 parameters, PDO mapping.

Everything here runs over SDO through canopen's RemoteNode (expedited transfers), before the
cyclic exchange starts. The PDO layouts are fixed by the master:

- RPDO 1 (0x200 + id, on SYNC): controlword 0x6040 (16 bit), target position 0x607A (32 bit),
  torque offset 0x60B2 (16 bit, per mille of the rated torque: the model's torque feed-forward)
- TPDO 1 (0x180 + id, every SYNC): statusword 0x6041, position actual value 0x6064
- TPDO 2 (0x280 + id, every SYNC): velocity actual value 0x606C, torque actual value 0x6077,
  current actual value 0x6078
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import canopen
from canopen.sdo import SdoAbortedError, SdoCommunicationError

from controller.fieldbus.scaling import AxisScaling, interpolation_period_code
from controller.errors import BusConfigError, BusTimeoutError

RPDO1 = struct.Struct("<Hih")  # controlword, target position, torque offset
TPDO1 = struct.Struct("<Hi")   # statusword, position actual value
TPDO2 = struct.Struct("<ihh")  # velocity actual value, torque actual value, current actual value
RPDO_BYTES = (RPDO1.size,)
TPDO_BYTES = (TPDO1.size, TPDO2.size)


@dataclass(frozen=True)
class AxisConfig:
    """What the master writes to one drive (drive units)."""

    period: float                  # [s]
    heartbeat_ms: int
    window: int                    # following error window [increments]
    timeout_ms: int                # following error time-out
    limits: tuple[int, int] | None  # software position limits [increments]
    quick_stop_decel: int          # [increments/s^2]
    loss_periods: int


def configure_axis(node: canopen.RemoteNode, axis: int, joint, scaling: AxisScaling,
                   cfg: AxisConfig) -> None:
    """Check the drive's mechanics against the robot file, write ``cfg``, map the PDOs.

    Raises
    ------
    BusConfigError
        The drive disagrees with the robot file, or refuses a value.
    BusTimeoutError
        The drive does not answer.
    """
    where = f"axis {axis} ({joint.name}, node {node.id})"
    try:
        encoder = node.sdo[0x608F][1].raw
        if encoder != joint.encoder_increments or node.sdo[0x608F][2].raw != 1:
            raise BusConfigError(
                f"{where}: encoder resolution 0x608F is {encoder} increments per revolution, the robot "
                f"file says {joint.encoder_increments}; fix encoder_increments in the robot file", axis)
        gear = (node.sdo[0x6091][1].raw, node.sdo[0x6091][2].raw)
        if gear != scaling.gear_fraction():
            raise BusConfigError(
                f"{where}: gear ratio 0x6091 is {gear[0]}:{gear[1]}, the robot file says "
                f"{joint.gear_ratio:g}; fix gear_ratio in the robot file", axis)
        value, index = interpolation_period_code(cfg.period)
        writes = [
            (0x6060, None, 8),
            (0x60C2, 1, value), (0x60C2, 2, index),
            (0x1017, None, cfg.heartbeat_ms),
            (0x6065, None, cfg.window), (0x6066, None, cfg.timeout_ms),
            (0x605A, None, 2), (0x6085, None, cfg.quick_stop_decel),
            (0x2010, None, cfg.loss_periods),
        ]
        if cfg.limits is not None:
            writes += [(0x607D, 1, cfg.limits[0]), (0x607D, 2, cfg.limits[1])]
        for obj, sub, val in writes:
            var = node.sdo[obj] if sub is None else node.sdo[obj][sub]
            try:
                var.raw = val
            except SdoAbortedError as exc:
                raise BusConfigError(f"{where}: drive refused 0x{obj:04X}"
                                     f"{'' if sub is None else f':{sub}'} = {val}: {exc}", axis) from exc
        _map_pdos(node)
    except SdoCommunicationError as exc:
        raise BusTimeoutError(f"{where}: no SDO answer during configuration ({exc}); "
                              "is the drive powered and on the bus?", axis) from exc


def restore_factory(node: canopen.RemoteNode, axis: int, joint) -> None:
    """0x1011:1 = "load": the drive restores all its default parameters at its next reset, so
    that nothing it stored (another node's 0x1010 "save") carries over into the cell."""
    where = f"axis {axis} ({joint.name}, node {node.id})"
    try:
        node.sdo[0x1011][1].raw = int.from_bytes(b"load", "little")
    except SdoAbortedError as exc:
        raise BusConfigError(f"{where}: refused to restore its factory parameters (0x1011:1): {exc}", axis) from exc
    except SdoCommunicationError as exc:
        raise BusTimeoutError(f"{where}: no SDO answer to 0x1011:1 (restore factory parameters) ({exc}); "
                              "is the drive powered and on the bus?", axis) from exc


#: The cyclic PDOs the master maps: (kind, number, communication index, mapping index, COB-ID
#: base, mapped objects).
PDO_LAYOUT = (
    ("RPDO", 1, 0x1400, 0x1600, 0x200, (0x6040, 0x607A, 0x60B2)),
    ("TPDO", 1, 0x1800, 0x1A00, 0x180, (0x6041, 0x6064)),
    ("TPDO", 2, 0x1801, 0x1A01, 0x280, (0x606C, 0x6077, 0x6078)),
)


def mapping_problem(node: canopen.RemoteNode) -> str | None:
    """What differs between the drive's PDO mapping (read over SDO) and :data:`PDO_LAYOUT`."""
    for kind, number, comm, mapping, base, objects in PDO_LAYOUT:
        cob = int(node.sdo[comm][1].raw)
        if cob & 0x7FF != base + node.id or cob & 0x80000000:
            return f"{kind}{number} COB-ID 0x{comm:04X}:1 is 0x{cob:08X}, configured 0x{base + node.id:03X} (enabled)"
        count = int(node.sdo[mapping][0].raw)
        got = [int(node.sdo[mapping][k].raw) >> 16 for k in range(1, count + 1)]
        if got != list(objects):
            shown = ", ".join(f"0x{o:04X}" for o in got) or "nothing"
            want = ", ".join(f"0x{o:04X}" for o in objects)
            return f"{kind}{number} mapping 0x{mapping:04X} holds {shown}, configured {want}"
    return None


def _map_pdos(node: canopen.RemoteNode) -> None:
    network = node.network
    layouts = [((node.rpdo if kind == "RPDO" else node.tpdo), number, base, objects)
               for kind, number, _, _, base, objects in PDO_LAYOUT]
    for pdos, number, base, objects in layouts:
        pdo = pdos[number]
        pdo.clear()
        for obj in objects:
            pdo.add_variable(obj)
        pdo.cob_id = base + node.id
        pdo.trans_type = 1
        pdo.enabled = True
        pdo.save()
    unused = node.rpdo[2]
    unused.clear()
    unused.cob_id = 0x300 + node.id
    unused.trans_type = 1
    unused.enabled = False
    unused.save()
    # The master decodes its TPDOs itself (one struct per frame); drop canopen's map listeners.
    for pdos in (node.rpdo, node.tpdo):
        for pdo in pdos.map.values():
            if pdo.cob_id is not None:
                try:
                    network.unsubscribe(pdo.cob_id, pdo.on_message)
                except (KeyError, ValueError):
                    pass
