"""The cache of job results: keyed by a hash of everything that decides a run.

A lockstep run is a function of its inputs, so a job whose inputs did not change need not run
again. The key (sha256, hex) covers:

- every file the run reads, by role, byte for byte: the program, the programs it CALLs (their
  POINTS tables are in them), the folder's ``tools.yaml``, the cell file, the robot file
  (:meth:`controller.batch.jobs.Bundle.digest_parts`);
- the program folder and cell file as named (the run's messages name them: ``file:line:col``);
- the run's options (robot, override, payload, plant, period, timeout: ``RunSettings``);
- the product: its version and a digest of its own source files (``controller/**``: ``.py``,
  ``.yaml``, ``.eds``), so a changed controller, even at the same version number, runs again.

Only deterministic outcomes are stored (``done``, ``failed``); one JSON file per key under the
cache folder (two-level fan-out), written atomically, read back with a size limit.
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from importlib import metadata
from pathlib import Path

import controller
from controller.batch.jobs import Job
from controller.batch.results import DETERMINISTIC, JobResult
from controller.outputs import write_atomic

#: Largest cache entry read back [bytes] (a result is a few KiB; per-instruction times grow it).
MAX_ENTRY_BYTES = 8 * 1024 * 1024
_PRODUCT_SUFFIXES = (".py", ".yaml", ".eds")


@lru_cache(maxsize=1)
def product_version() -> str:
    """``VERSION+SOURCEDIGEST``: the installed version and a digest of the package's files."""
    try:
        version = metadata.version("robot-cell")
    except metadata.PackageNotFoundError:
        version = controller.__version__
    root = Path(controller.__file__).parent
    digest = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.suffix in _PRODUCT_SUFFIXES and p.is_file()):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return f"{version}+{digest.hexdigest()[:16]}"


def job_key(job: Job, product: str | None = None) -> str:
    """The sha256 (hex) of everything that decides ``job``'s run (see the module docstring)."""
    h = hashlib.sha256()

    def part(name: str, data: bytes) -> None:   # length-prefixed: no two inputs hash alike
        h.update(f"{name}\0{len(data)}\0".encode())
        h.update(data)

    part("product", (product or product_version()).encode())
    part("program", job.bundle.program.encode())
    # the paths as given: the run's messages name them (file:line:col), so they decide it too
    part("folder", job.bundle.folder.encode())
    part("cell path", (job.bundle.cell[0] if job.bundle.cell is not None else "").encode())
    for name, data in job.bundle.digest_parts():
        part(name, data)
    part("settings", json.dumps(job.settings.as_dict(), sort_keys=True).encode())
    return h.hexdigest()


class ResultCache:
    """Results on disk under ``folder``; ``get`` gives None for a key not (or badly) stored."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)

    def _path(self, key: str) -> Path:
        if len(key) != 64 or any(c not in "0123456789abcdef" for c in key):
            raise ValueError(f"a cache key is 64 hex digits, got {key!r}")
        return self.folder / key[:2] / f"{key}.json"

    def get(self, key: str) -> JobResult | None:
        path = self._path(key)
        try:
            with path.open("rb") as f:
                data = f.read(MAX_ENTRY_BYTES + 1)
            if len(data) > MAX_ENTRY_BYTES:
                return None
            result = JobResult.from_dict(json.loads(data))
        except (OSError, ValueError, TypeError):
            return None          # missing, partial or foreign: the job runs again
        return result if result.key == key and result.outcome in DETERMINISTIC else None

    def put(self, result: JobResult) -> bool:
        """Store ``result`` under its key (deterministic outcomes only); True when stored."""
        if result.outcome not in DETERMINISTIC or not result.key:
            return False
        path = self._path(result.key)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, json.dumps({**result.to_dict(), "cached": False}, sort_keys=True))
        return True
