"""Output files the controller writes for people: checked before the work, created with the umask.

The writers (trajectories, URDF, programs) write atomically through a temporary file from
:func:`tempfile.mkstemp`, which is created mode 0600; :func:`file_mode` is the mode an ordinary
``open(path, "w")`` would give (0666 minus the user's umask), so that a trajectory gets the same
permissions as a figure next to it. :func:`check_writable` lets a command fail at once, with
one line naming the option and the reason, instead of after a long run.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from controller.errors import ControllerError


def _umask() -> int:
    try:   # Linux: read it without changing it (os.umask would race other threads)
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def file_mode() -> int:
    """The permission bits of a newly created file under the present umask (e.g. 0o644)."""
    return 0o666 & ~_umask()


def _why(exc: OSError) -> str:
    return (exc.strerror or str(exc)).lower()


def check_writable(path: str | Path, what: str, folder: bool = False) -> Path:
    """Check that ``path`` (a file, or with ``folder`` a folder that may not exist yet) can be
    written, by creating and removing a probe file where it will go; raises ControllerError
    ``"{what} {path}: cannot write there (reason); ..."``. Returns the path."""
    path = Path(path)
    if folder:
        if path.exists() and not path.is_dir():
            raise ControllerError(f"{what} {path}: is a file, not a folder; give a folder name")
        target_dir = path
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ControllerError(f"{what} {path}: cannot create the folder ({_why(exc)}); "
                                  "give a folder you can write to") from None
    else:
        if path.is_dir():
            raise ControllerError(f"{what} {path}: is a folder; give a file name")
        target_dir = path.parent
        if target_dir.exists() and not target_dir.is_dir():
            raise ControllerError(f"{what} {path}: {target_dir} is a file, not a folder; "
                                  "give a path in a folder")
        if not target_dir.is_dir():
            raise ControllerError(f"{what} {path}: the folder {target_dir} does not exist; "
                                  "create it or give another path")
    try:
        fd, probe = tempfile.mkstemp(prefix=".write-check-", dir=target_dir)
        os.close(fd)
        os.unlink(probe)
        if not folder and path.exists():
            with open(path, "a"):
                pass
    except OSError as exc:
        raise ControllerError(f"{what} {path}: cannot write there ({_why(exc)}); "
                              "give a path you can write to") from None
    return path


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` so that readers see the old or the new file, never a
    part: write a temporary file in the same folder, fsync it, rename it over the old one."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.fchmod(fd, file_mode())   # mkstemp makes 0600; the user's umask decides
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    try:
        dir_fd = os.open(path.parent, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(dir_fd)
    except OSError:
        pass
    finally:
        os.close(dir_fd)
