"""CANopen meaning of a frame, for monitors and log viewers (``controller bus dump``).

:func:`describe_frame` names the service by its COB-ID (CiA 301 predefined connection set) and
decodes the payloads this cell uses: NMT, SYNC, EMCY, heartbeat, SDO, and the master's PDO
layouts (RPDO 1 = controlword + target position [+ torque offset], TPDO 1 = statusword +
position, TPDO 2 = velocity + torque [+ current], drive units).
"""

from __future__ import annotations

import struct

from canopen import nmt as canopen_nmt

from controller.fieldbus import cia402 as sm
from controller.bus.feedback import emcy_meaning

NMT_COMMANDS = {0x01: "start", 0x02: "stop", 0x80: "enter pre-operational", 0x81: "reset node",
                0x82: "reset communication"}
# canopen's table of NMT states, in lower case; a heartbeat of state 0 is a boot-up message
NMT_STATES = {code: name.lower() for code, name in canopen_nmt.NMT_STATES.items()} | {0x00: "boot-up"}
_SDO_REQUESTS = {0x20: "download", 0x40: "upload", 0x60: "download segment", 0x00: "download segment",
                 0x80: "abort"}
_SDO_RESPONSES = {0x60: "download ok", 0x40: "upload", 0x20: "download segment ok", 0x00: "upload segment",
                  0x80: "abort"}


def describe_frame(can_id: int, data: bytes) -> str:
    """A one-line reading of a frame, e.g. ``TPDO1 node 3: OPERATION ENABLED (0x1237) pos 0``."""
    data = bytes(data)
    function, node = can_id & 0x780, can_id & 0x7F
    if can_id == 0x000 and len(data) >= 2:
        target = "all nodes" if data[1] == 0 else f"node {data[1]}"
        return f"NMT {NMT_COMMANDS.get(data[0], f'command 0x{data[0]:02X}')} -> {target}"
    if can_id == 0x080:
        return "SYNC"
    if function == 0x080 and len(data) >= 3:
        code = struct.unpack_from("<H", data)[0]
        return f"EMCY node {node}: 0x{code:04X} {emcy_meaning(code)} (register 0x{data[2]:02X})"
    if function == 0x700 and data:
        return f"heartbeat node {node}: {NMT_STATES.get(data[0] & 0x7F, f'state 0x{data[0]:02X}')}"
    if function in (0x580, 0x600) and len(data) >= 4:
        index, sub = struct.unpack_from("<HB", data, 1)
        table = _SDO_RESPONSES if function == 0x580 else _SDO_REQUESTS
        kind = table.get(data[0] & 0xE0, f"ccs 0x{data[0]:02X}")
        who = "SDO answer from" if function == 0x580 else "SDO request to"
        tail = ""
        if data[0] & 0xE0 == 0x80 and len(data) >= 8:
            tail = f" code 0x{struct.unpack_from('<I', data, 4)[0]:08X}"
        return f"{who} node {node}: {kind} 0x{index:04X}:{sub}{tail}"
    if function == 0x200 and len(data) in (6, 8):
        cw, target = struct.unpack_from("<Hi", data)
        offset = f" torque offset {struct.unpack_from('<h', data, 6)[0] / 10:g} % rated" if len(data) == 8 else ""
        return f"RPDO1 node {node}: controlword 0x{cw:04X} ({sm.command_of(cw)}) target {target}{offset}"
    if function == 0x180 and len(data) == 6:
        sw, position = struct.unpack("<Hi", data)
        return f"TPDO1 node {node}: {sm.decode_state(sw)} (0x{sw:04X}) position {position}"
    if function == 0x280 and len(data) in (6, 8):
        velocity, torque = struct.unpack_from("<ih", data)
        current = f" current {struct.unpack_from('<h', data, 6)[0] / 10:g} % rated" if len(data) == 8 else ""
        return f"TPDO2 node {node}: velocity {velocity} inc/s torque {torque / 10:g} % rated{current}"
    return f"0x{can_id:03X} {data.hex().upper()}"
