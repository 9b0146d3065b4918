"""Store/restore parameters (0x1010/0x1011): a drive's "EEPROM", one JSON file per drive.

CiA 301: writing the signature ``"save"`` (0x65766173) to 0x1010 sub 1 (all parameters),
2 (communication, 0x1000-0x1FFF), 3 (application, 0x6000-0x9FFF) or 4 (manufacturer,
0x2000-0x5FFF) stores the drive's present values of that group; writing ``"load"``
(0x64616F6C) to 0x1011 with the same sub-indices forgets them, so that the factory values
apply again from the next power-up or NMT reset. On power-up and on reset node (reset
communication: communication parameters only) the drive starts from its factory values and
then takes the stored ones.

Stored are the writable parameters, not commands or set-points (controlword, modes of
operation, targets, offsets; see :data:`NOT_STORED`). The file of node ``n`` is
``<folder>/node-<n>.json``; the folder is ``emulate_drives(..., parameter_dir=...)`` or, by
default, the user's state directory (``$XDG_STATE_HOME/robot-cell/drives``, else
``~/.local/state/robot-cell/drives``). Files are written atomically (temporary file, fsync,
rename), so a crash leaves the old or the new file, never half of one.
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path

from controller.outputs import write_atomic

logger = logging.getLogger(__name__)

SAVE = int.from_bytes(b"save", "little")
LOAD = int.from_bytes(b"load", "little")
GROUPS = {1: (0x1000, 0xA000), 2: (0x1000, 0x2000), 3: (0x6000, 0xA000), 4: (0x2000, 0x6000)}
NOT_STORED = frozenset({0x1003, 0x1010, 0x1011, 0x6040, 0x6060, 0x607A, 0x60FF, 0x6071,
                        0x60B1, 0x60B2})
MAX_FILE_BYTES = 1 << 20
FORMAT = 1


def default_dir() -> Path:
    """The per-user folder of the drives' stored parameters."""
    base = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(base) / "robot-cell" / "drives"


def cabinet_dir() -> Path:
    """The folder of the stored parameters of a cabinet's own drives (``controller serve``, ``run``):
    apart from :func:`default_dir`, so that what the standalone drives store never reaches a
    cabinet, nor the other way round."""
    return default_dir().parent / "cabinet-drives"


class ParameterStore:
    """The stored parameters of one node: ``{(index, sub): raw bytes}`` kept in a file."""

    def __init__(self, folder: Path | str | None, node_id: int):
        self.folder = Path(folder) if folder is not None else default_dir()
        self.path = self.folder / f"node-{node_id}.json"

    def load(self) -> dict[tuple[int, int], bytes]:
        """The stored values (empty if none); a damaged file is reported and ignored."""
        try:
            return self.read()
        except ValueError as exc:
            logger.warning("%s: stored drive parameters ignored (%s); the drive uses its factory "
                           "values: delete the file or store again", self.path, exc)
            return {}

    def read(self) -> dict[tuple[int, int], bytes]:
        """The stored values (empty if there is no file); ValueError says what is wrong with a
        damaged one (too large, not JSON, nested too deeply, not this format)."""
        try:
            if self.path.stat().st_size > MAX_FILE_BYTES:
                raise ValueError(f"larger than {MAX_FILE_BYTES} bytes")
            raw = json.loads(self.path.read_text(encoding="utf-8"))
            if not isinstance(raw, dict) or raw.get("format") != FORMAT or not isinstance(raw.get("objects"), dict):
                raise ValueError(f"expected {{'format': {FORMAT}, 'objects': {{...}}}}")
            out = {}
            for key, value in raw["objects"].items():
                index, sub = (int(part, 16) for part in key.split(":"))
                out[(index, sub)] = bytes.fromhex(value)
            return out
        except FileNotFoundError:
            return {}
        except RecursionError:
            raise ValueError("nested too deeply") from None
        except (OSError, UnicodeDecodeError, TypeError) as exc:
            raise ValueError(str(exc)) from None

    def save(self, values: dict[tuple[int, int], bytes], group: int) -> None:
        """Replace the stored values of ``group`` (0x1010 sub-index) by ``values``."""
        lo, hi = GROUPS[group]
        kept = {k: v for k, v in self.load().items() if not lo <= k[0] < hi}
        kept.update({k: v for k, v in values.items() if lo <= k[0] < hi})
        self._write(kept)

    def forget(self, group: int) -> None:
        """0x1011: drop the stored values of ``group``."""
        lo, hi = GROUPS[group]
        kept = {k: v for k, v in self.load().items() if not lo <= k[0] < hi}
        if kept:
            self._write(kept)
        else:
            try:
                self.path.unlink()
            except FileNotFoundError:
                pass

    def _write(self, values: dict[tuple[int, int], bytes]) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        body = json.dumps({"format": FORMAT, "objects": {f"{i:04X}:{s:02X}": v.hex()
                                                         for (i, s), v in sorted(values.items())}},
                          indent=1)
        write_atomic(self.path, body)


def storable(index: int) -> bool:
    """Whether object ``index`` is a parameter 0x1010 stores."""
    return index not in NOT_STORED and index < 0xA000
