"""The token that guards a cabinet served off loopback: read from a file, or created in one.

A created token file is readable by its owner only (0600), written atomically, and holds one
line of 43 URL-safe characters (256 random bits). ``ControllerClient(..., token=...)`` and
``pendant --connect ... --token-file`` send it as the first request.
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path

from controller.errors import ControllerError

MAX_TOKEN = 256   # characters


def read_token(path: str | Path) -> str:
    """The token in ``path``; raises ControllerError saying what is wrong with the file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")[: MAX_TOKEN + 2].strip()
    except OSError as exc:
        raise ControllerError(f"--token-file {path}: cannot read it ({exc.strerror or exc})") from None
    if not text or len(text) > MAX_TOKEN or any(c.isspace() for c in text):
        raise ControllerError(f"--token-file {path}: must hold one token of 1 to {MAX_TOKEN} characters "
                              "without spaces")
    return text


def others_may_read(path: str | Path) -> bool:
    """Whether users other than the owner may read or write the token file (its mode)."""
    try:
        return bool(os.stat(path).st_mode & 0o077)
    except OSError:
        return False


def load_or_create_token(path: str | Path) -> tuple[str, bool]:
    """``(token, created)``: the token in ``path``, or a new one written there (mode 0600)."""
    path = Path(path)
    if path.exists():
        return read_token(path), False
    token = secrets.token_urlsafe(32)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(token + "\n")
            f.flush()
            os.fsync(f.fileno())
    except OSError as exc:
        raise ControllerError(f"--token-file {path}: cannot create it ({exc.strerror or exc})") from None
    return token, True
