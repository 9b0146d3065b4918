"""What the cabinet's own drives had stored, looked at before they boot (issue 25, item 3).

The cabinet's emulated drives keep their stored parameters (0x1010 "save") in a folder of their
own (:func:`controller.drives.storage.cabinet_dir`), and the master has them restore their
factory values at every boot (0x1011 "load", then NMT reset), which also removes the file: so
nothing another node stored reaches the cabinet. What such a file held is worth saying, though:
a value that differs from the factory one (another node changed the drive and stored it), an
entry that is not a stored parameter at all, a file that is damaged or too large. Each is a
warning alarm at start (and a log line) naming the file, the objects (index:sub, the stored and
the factory value) and what the cabinet did.
"""

from __future__ import annotations

from pathlib import Path

import canopen

from controller.drives.drive_set import DEFAULT_NODE_IDS, factory_of
from controller.drives.storage import ParameterStore, cabinet_dir, storable
from controller.fieldbus.eds import object_dictionary
from controller.fieldbus.scaling import AxisScaling

#: Objects named per file at most (the rest are counted).
MAX_NAMED = 8


def drives_folder(interface: str, master_options: dict, drive_options: dict) -> Path | None:
    """The folder the cabinet's emulated drives store in, if they restore their factory values
    at boot (None: a real bus brings its own drives, or the caller keeps the stored values)."""
    if interface != "virtual" or not master_options.get("restore_factory", True):
        return None
    folder = drive_options.get("parameter_dir")
    return Path(folder) if folder is not None else cabinet_dir()


def stored_findings(robot, folder: Path, node_ids=DEFAULT_NODE_IDS) -> list[tuple[int, str]]:
    """``(axis, text)`` for each stored-parameter file in ``folder`` of the drives of ``robot``
    that holds something the cabinet does not keep (see the module docstring)."""
    out = []
    for axis, (node_id, joint) in enumerate(zip(node_ids, robot.joints), start=1):
        store = ParameterStore(folder, node_id)
        where = f"axis {axis} ({joint.name}, node {node_id})"
        try:
            stored = store.read()
        except ValueError as exc:
            out.append((axis, f"stored drive parameters: {store.path} is damaged ({exc}): ignored and "
                              f"removed; the drive of {where} starts from its factory values"))
            continue
        if not stored:
            continue
        od = object_dictionary(node_id)
        factory = factory_of(joint, AxisScaling.of_joint(joint))
        notes = [n for n in (_note(od, factory, key, raw) for key, raw in sorted(stored.items())) if n]
        if notes:
            more = f" and {len(notes) - MAX_NAMED} more" if len(notes) > MAX_NAMED else ""
            out.append((axis, f"stored drive parameters: {store.path} holds {'; '.join(notes[:MAX_NAMED])}{more}: "
                              f"the cabinet restored the factory values of {where} (the file is removed; "
                              "`controller drives` stores in a folder of its own)"))
    return out


def _note(od: canopen.ObjectDictionary, factory: dict, key: tuple[int, int], raw: bytes) -> str | None:
    """What a stored entry is, if it is not simply the factory value."""
    index, sub = key
    where = f"0x{index:04X}:{sub}"
    var = od.get_variable(index, sub) if 0 <= index <= 0xFFFF and 0 <= sub <= 0xFF else None
    if var is None:
        return f"{where} (no such object: invalid)"
    if not storable(index) or not var.writable:
        return f"{where} {var.name} (not a stored parameter: invalid)"
    if len(raw) * 8 != len(var):
        return f"{where} {var.name} ({len(raw)} bytes stored, the object has {len(var) // 8}: invalid)"
    try:
        value = var.decode_raw(raw)
    except (ValueError, UnicodeDecodeError):
        return f"{where} {var.name} (not a {var.name} value: invalid)"
    want = factory.get(key, var.default)
    if value == want:
        return None
    return f"{where} {var.name} = {value!r} (factory {want!r})"
