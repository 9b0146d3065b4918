"""The drive's object dictionary as a node gets it: the EDS parsed once, a fresh copy each time.

Every cabinet builds twelve object dictionaries from the same data sheet (six drives, and the
master's view of each), and a cabinet restarted in the same process builds them again: parsing
the EDS's 2,800 entries costs about 35 ms a node, a copy of the parsed dictionary a fifth of that.
Each node still owns its dictionary (no node sees another's changes), and a data sheet whose file
changed on disk is parsed again.
"""

from __future__ import annotations

import copy
import threading
from pathlib import Path

import canopen
from canopen.objectdictionary import ObjectDictionary

from controller.fieldbus import EDS_PATH

_lock = threading.Lock()
_parsed: dict[tuple[str, int, int, int | None], ObjectDictionary] = {}


def object_dictionary(node_id: int | None, eds: Path = EDS_PATH) -> ObjectDictionary:
    """A new object dictionary of ``eds`` for node ``node_id`` (``$NODEID`` substituted; None: as
    written), equal to what ``canopen.import_od(eds, node_id)`` returns."""
    stat = Path(eds).stat()
    key = (str(eds), stat.st_mtime_ns, stat.st_size, node_id)
    with _lock:
        parsed = _parsed.get(key)
        if parsed is None:
            for old in [k for k in _parsed if k[0] == key[0] and k[1:3] != key[1:3]]:
                del _parsed[old]                     # the file changed: forget its old parse
            parsed = _parsed[key] = canopen.import_od(str(eds), node_id)
        return copy.deepcopy(parsed)
