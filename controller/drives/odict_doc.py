"""Write ``docs/object-dictionary.md`` from the emulated drive's EDS.

``python -m controller.drives.odict_doc [PATH]`` (default ``docs/object-dictionary.md`` under the
repository root). The page is generated, never edited by hand: ``tests/bus/test_object_dictionary.py``
checks that it matches the EDS.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import canopen
from canopen.objectdictionary import ODArray, ODVariable, datatypes

from controller.fieldbus import EDS_PATH

DOC_PATH = Path(__file__).resolve().parents[2] / "docs" / "object-dictionary.md"
_TYPES = {datatypes.BOOLEAN: "BOOL", datatypes.INTEGER8: "INT8", datatypes.INTEGER16: "INT16",
          datatypes.INTEGER32: "INT32", datatypes.UNSIGNED8: "UINT8", datatypes.UNSIGNED16: "UINT16",
          datatypes.UNSIGNED32: "UINT32", datatypes.VISIBLE_STRING: "VISIBLE_STRING"}
# The drive's units (no factor group: user units are drive units).
_UNITS = {
    0x6062: "inc", 0x6064: "inc", 0x6065: "inc", 0x6067: "inc", 0x607A: "inc", 0x607C: "inc",
    0x607D: "inc", 0x60F4: "inc", 0x606C: "inc/s", 0x606D: "inc/s", 0x606F: "inc/s",
    0x60FF: "inc/s", 0x60B1: "inc/s", 0x6081: "inc/s", 0x6099: "inc/s", 0x6083: "inc/s²",
    0x6084: "inc/s²", 0x6085: "inc/s²", 0x609A: "inc/s²", 0x6071: "‰ rated", 0x6077: "‰ rated",
    0x6078: "‰ rated", 0x60B2: "‰ rated", 0x6080: "rpm", 0x6066: "ms", 0x6068: "ms", 0x606E: "ms", 0x6070: "ms",
    0x1017: "ms", 0x100C: "ms", 0x1006: "µs", 0x2010: "SYNC periods", 0x2012: "µs",
    0x6063: "inc", 0x606B: "inc/s", 0x607F: "inc/s", 0x6072: "‰ rated", 0x6074: "‰ rated", 0x1015: "100 µs",
}
HEADER = """# Object dictionary of the emulated drive

Generated from `controller/fieldbus/sr4c_drive.eds` by `python -m controller.drives.odict_doc`; do not
edit by hand. Units: `inc` = encoder increments at the motor (0x608F:1 per motor revolution),
`‰ rated` = per mille of the motor's rated torque (0x6078: of its rated current); every node has the same dictionary
(`$NODEID` in a default is the node id).

Modes of operation (0x6060/0x6061, 0x6502 = 0x3A5): profile position 1, profile velocity 3,
homing 6, cyclic synchronous position 8, velocity 9, torque 10; motion profile type 0x6086: 0
(linear ramp) only. Homing methods (0x6098): 1-6, 17-22, 35, 37. An incremental drive (0x2011 =
1) has no valid position before homing: it acknowledges no profile-position set-point and holds
in CSP.

How the drive stops (the ramp, then the state it ends in):

| option code | 0 | 1 | 2 | 3 / 4 | 5 | 6 | 7 / 8 |
|---|---|---|---|---|---|---|---|
| 0x605A quick stop | brake at once, SWITCH ON DISABLED | 0x6084, SWITCH ON DISABLED | 0x6085, SWITCH ON DISABLED | torque limit, SWITCH ON DISABLED | 0x6084, stays QUICK STOP ACTIVE | 0x6085, stays | torque limit, stays |
| 0x605B shutdown | brake at once | 0x6084, then READY TO SWITCH ON | | | | | |
| 0x605C disable operation | brake at once | 0x6084, then SWITCHED ON | | | | | |
| 0x605D halt (bit 8) | | 0x6084, stays enabled | 0x6085 | torque limit | | | |
| 0x605E fault reaction | brake at once | 0x6084, then FAULT | 0x6085, then FAULT | torque limit, then FAULT | | | |

"Torque limit" brakes at the peak torque (current limit; the axis model has no voltage limit,
so 4 and 8 do the same); an encoder fault (0x7305) brakes at once whatever 0x605E says.
Factory settings: 0x605A 2, 0x605B 0, 0x605C 1, 0x605D 1, 0x605E 0.

Statusword 0x6041: bits 0-13 as CiA 402 defines them; bit 14 (manufacturer-specific) = 1 while
the holding brake is released, 0 while it is closed (it opens the release time, 0.1 s, after
OPERATION ENABLED and closes when the power stage goes off after a stop; a failed brake reads
closed and the drive faults with EMCY 0xFF10 once the axis slips). A drive without a brake model
(the inertia-only plant) reports its brake output: released exactly while powered. Bit 15 is 0.

Digital inputs 0x60FD: bit 0 negative limit switch, bit 1 positive limit switch, bit 2 home
switch (their positions are in the robot file). 0x2010, 0x2011 and 0x2012 are the drive's own.

The drive's clock: a control cycle of 0x2012 µs (1 ms) runs the profile generators (profile
position, profile velocity, homing, the stop ramps), the statusword and the event-driven PDOs;
the axis steps one interpolation period 0x60C2 at a time. While SYNC comes at least every
0x60C2 the axis steps at each SYNC (phase-locked; CSP takes each SYNC's set-point); without
SYNC, or with SYNC at a longer period, it steps every 0x60C2 of the drive's own time (wall
time alone, bus time in lockstep) and CSP interpolates the set-points over the SYNC interval
observed (averaged over about eight SYNCs), one interval and one step behind them. A new
profile-position set-point is acknowledged (bit 12), and the bits of a new mode are shown, at
once. Profile position brakes in the cycle after which braking still ends on the target and
passes a 40 ms moving-average reference filter, so a move ends within its window (0x6067)
without overshooting it. A drive in a cyclic mode faults with
0x8700 when SYNC stops for 0x2010 periods, 0x8250 when RPDOs do.

PDOs (CiA 301) exist only in OPERATIONAL (an RPDO received in another state is dropped), and
SDO requests are not answered in STOPPED. Transmission types: RPDO 0-240 take effect at the
next SYNC, 254/255 on receipt; TPDO 1-240 go out every n-th SYNC, 0 at a SYNC after their data
changed, 254/255 when their data changes (no sooner than the inhibit time sub 3 [100 µs] after
the last one) and at least every event timer sub 5 [ms] if not 0; 252/253 (RTR only) and
241-251 are refused (0x06090030). A mapping changes only by the standard sequence (invalidate
the PDO with bit 31 of sub 1, sub 0 = 0, the entries, sub 0 = n, validate); a wrong step is
refused: 0x08000022 (mapping while the PDO is valid, an entry while sub 0 is not 0; inhibit
time or SYNC start value while valid), 0x06020000 / 0x06090011 (no such object / sub-index),
0x06040041 (not mappable, or not writable for an RPDO), 0x06040043 (a length that is not the
object's), 0x06040042 (more than 8 bytes or 8 entries), 0x06090030 (a COB-ID changed while
valid, an extended COB-ID), 0x06010002 (read-only). A VAR has sub-index 0 only and an array the
sub-indices listed here; others are 0x06090011. Values outside an entry's range (the column
below, the EDS's LowLimit/HighLimit) are refused with 0x06090031 / 0x06090032. 0x1001 sets the
generic bit and the class of the error: current (2xxx), voltage, temperature, communication
(81xx, 82xx, 8700), device profile (86xx: following error, software limit), manufacturer (7xxx,
FFxx). A lost life guarding or consumed heartbeat (0x1016) acts as 0x6007 says (1: fault), then
NMT as 0x1029:1 says (factory: no change).

Not modelled: 0x1015 (EMCY inhibit time), 0x1800:6 (SYNC start value), 0x607E (polarity: only 0),
0x60FE (digital outputs: stored, not wired), RTR-only PDOs, dummy mapping, SDO block transfer,
LSS, a position or velocity factor (user units are drive units).
Defaults are the EDS's; at power-up the emulated drive sets the axis-dependent ones (encoder
and gear, position limits, windows, profile and homing speeds and accelerations, 0x6080)
from the robot file, then any parameters stored with 0x1010.

| index | sub | name | type | access | PDO | default | range | unit |
|---|---|---|---|---|---|---|---|---|
"""


def _default(var: ODVariable) -> str:
    raw = getattr(var, "default_raw", None)
    if isinstance(raw, str) and raw.startswith("$NODEID"):
        return raw.replace(" ", "")
    value = var.default
    if value is None:
        return ""
    if isinstance(value, int) and var.data_type in (datatypes.UNSIGNED32,) and value >= 0x80:
        return f"0x{value:08X}"
    return str(value)


def _row(index: int, sub: str, var: ODVariable, name: str) -> str:
    unit = "" if sub == "0" else _UNITS.get(index, "")
    limits = "" if var.min is None and var.max is None else f"{var.min}..{var.max}"
    return (f"| 0x{index:04X} | {sub} | {name} | {_TYPES.get(var.data_type, hex(var.data_type))} | "
            f"{var.access_type} | {'yes' if var.pdo_mappable else ''} | {_default(var)} | {limits} | {unit} |\n")


def render(eds: Path = EDS_PATH) -> str:
    """The page for ``eds`` (markdown)."""
    od = canopen.import_od(str(eds))
    lines = [HEADER]
    for index in sorted(od.indices):
        obj = od[index]
        if isinstance(obj, ODVariable):
            lines.append(_row(index, "", obj, obj.name))
            continue
        kind = "array" if isinstance(obj, ODArray) else "record"
        lines.append(f"| 0x{index:04X} | | **{obj.name}** ({kind}) | | | | | | |\n")
        for sub in sorted(obj.subindices):
            var = obj.subindices[sub]
            lines.append(_row(index, str(sub), var, var.name))
    return "".join(lines)


def write(path: Path) -> None:
    """Write the page atomically."""
    text = render()
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name, suffix=".tmp", dir=path.parent)
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("path", nargs="?", default=str(DOC_PATH), help="output (default: %(default)s)")
    args = parser.parse_args(argv)
    write(Path(args.path))
    print(f"wrote {args.path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
