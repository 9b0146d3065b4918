"""Keep docs/api.md's command table in step with the registry: ``python -m controller.runtime.wire.api_doc``."""

from __future__ import annotations

import sys
from pathlib import Path

from controller.runtime.wire.registry import markdown_table

BEGIN, END = "<!-- commands: generated -->\n", "<!-- end of commands -->"


def render(text: str) -> str:
    """``text`` (docs/api.md) with its generated table replaced by the registry's."""
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return head + BEGIN + markdown_table() + "\n" + END + tail


def main(argv: list[str]) -> int:
    path = Path(argv[0] if argv else "docs/api.md")
    text = path.read_text(encoding="utf-8")
    new = render(text)
    if new != text:
        path.write_text(new, encoding="utf-8")
    print(f"{path}: {'updated' if new != text else 'up to date'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
