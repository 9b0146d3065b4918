"""The EDS: complete, loads in canopen without a warning, and docs/object-dictionary.md matches it."""

from __future__ import annotations

import logging
import re
import warnings
from pathlib import Path

import canopen

from controller.drives import pdo_codec
from controller.fieldbus import EDS_PATH
from controller.drives.odict_doc import DOC_PATH, render


def test_the_eds_loads_without_warnings(caplog):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with caplog.at_level(logging.DEBUG, logger="canopen"):
            od = canopen.import_od(str(EDS_PATH), 1)
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]
    assert od[0x6502].default == 0x3A5


def test_the_object_lists_of_the_eds_name_every_object_once():
    text = EDS_PATH.read_text(encoding="utf-8")
    sections = {int(m, 16) for m in re.findall(r"^\[([0-9A-F]{4})\]$", text, re.M)}
    listed = []
    for block in ("MandatoryObjects", "OptionalObjects", "ManufacturerObjects"):
        body = re.search(rf"^\[{block}\]\n((?:.+\n)+)", text, re.M).group(1)
        count = int(re.search(r"SupportedObjects=(\d+)", body).group(1))
        entries = [int(v, 16) for v in re.findall(r"^\d+=0x([0-9A-F]{4})$", body, re.M)]
        assert len(entries) == count, block
        listed += entries
    assert sorted(listed) == sorted(sections)


def test_every_object_the_drive_uses_is_in_the_eds():
    od = canopen.import_od(str(EDS_PATH), 1)
    used = set(pdo_codec.ATTRIBUTES)
    for path in sorted(Path(pdo_codec.__file__).parent.glob("*.py")):   # every module of the drive
        source = path.read_text(encoding="utf-8")
        used |= {int(m, 16) for m in re.findall(r"read_int\((0x[0-9A-F]{4})", source)}
        used |= {int(m, 16) for m in re.findall(r"index == (0x[0-9A-F]{4})", source)}
    missing = sorted(i for i in used if i not in od)
    assert not missing, [hex(i) for i in missing]


def test_the_object_dictionary_page_is_up_to_date():
    assert DOC_PATH.read_text(encoding="utf-8") == render(), \
        "docs/object-dictionary.md is stale: run python -m controller.drives.odict_doc"


def _entries(od):
    """Every variable of ``od`` as (index, subindex, name, default, min, max, access)."""
    out = []
    for obj in od.values():
        for var in (obj.values() if hasattr(obj, "values") else [obj]):
            out.append((var.index, var.subindex, var.name, var.default, var.min, var.max, var.access_type))
    return sorted(out, key=lambda e: (e[0], e[1]))


def test_each_node_gets_its_own_dictionary_equal_to_a_fresh_parse(tmp_path):
    """The EDS is parsed once per process; each node still gets what canopen.import_od gives
    (its node id in the COB-IDs), owns it alone, and an EDS changed on disk is parsed again."""
    from controller.fieldbus.eds import object_dictionary

    for node_id in (1, 6):
        assert _entries(object_dictionary(node_id)) == _entries(canopen.import_od(str(EDS_PATH), node_id))
    assert object_dictionary(3)[0x1400][1].default == 0x200 + 3       # RPDO1's COB-ID of node 3
    first, second = object_dictionary(2), object_dictionary(2)
    first[0x6502].default = 0
    assert second[0x6502].default == 0x3A5 and object_dictionary(2)[0x6502].default == 0x3A5
    eds = tmp_path / "drive.eds"
    text = EDS_PATH.read_text(encoding="utf-8")
    eds.write_text(text, encoding="utf-8")
    assert object_dictionary(1, eds)[0x6502].default == 0x3A5
    eds.write_text(text.replace("DefaultValue=0x000003A5", "DefaultValue=0x000003A4", 1) + "\n", encoding="utf-8")
    assert object_dictionary(1, eds)[0x6502].default == 0x3A4
