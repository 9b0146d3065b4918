"""What the command table generates, once, as files in the repository: docs/api.md's command
table and the client's typed methods (:mod:`controller.runtime.wire.client_commands`).

``python -m controller.runtime.wire.api_doc`` rewrites both from the table; a test checks that
neither is stale.
"""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

from controller.runtime.wire.registry import _MISSING, COMMANDS, Arg, markdown_table

BEGIN, END = "<!-- commands: generated -->\n", "<!-- end of commands -->"
#: The generated module of the client's methods.
CLIENT_MODULE = Path(__file__).with_name("client_commands.py")
#: Command names that are Python keywords, as methods.
METHOD_NAMES = {"continue": "continue_"}


def render(text: str) -> str:
    """``text`` (docs/api.md) with its generated table replaced by the registry's."""
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return head + BEGIN + markdown_table() + "\n" + END + tail


def _annotation(arg: Arg) -> str:
    kinds = arg.kind if isinstance(arg.kind, tuple) else (arg.kind,)
    text = " | ".join(k.__name__ for k in kinds)
    return text + " | None" if arg.nullable or arg.default is None else text


def client_source() -> str:
    """The source of :mod:`controller.runtime.wire.client_commands`: one typed method per API command."""
    out = ['"""The client\'s typed commands, one method per API command (generated from the command table by',
           '``python -m controller.runtime.wire.api_doc``: do not edit; docs/api.md says what each does)."""',
           "", "from __future__ import annotations", "", "from abc import ABC, abstractmethod",
           "from typing import Any", "", "from controller.runtime.wire.jsonrpc import Reply", "", "",
           "class ClientCommands(ABC):",
           '    """``client.servo_on()``, ``client.jog(frame="joint", axis=1, direction=1)``, ...: each sends its',
           '    command with :meth:`request` and returns the :class:`Reply`."""', "",
           "    @abstractmethod",
           "    def request(self, name: str, args: dict[str, Any]) -> Reply:",
           '        """Send command ``name`` with ``args`` and wait for its reply."""', ""]
    for spec in COMMANDS.values():
        params = [f"{n}: {_annotation(a)}" + ("" if a.default is _MISSING else f" = {a.default!r}")
                  for n, a in spec.args.items()]
        signature = "self" + (", *, " + ", ".join(params) if params else "")
        args = "{" + ", ".join(f'"{n}": {n}' for n in spec.args) + "}"
        doc = textwrap.wrap(spec.doc.replace("\\", "\\\\").replace('"""', "'''"), 96)
        doc[0] = '"""' + doc[0]
        doc[-1] += '"""'
        head = f"    def {METHOD_NAMES.get(spec.name, spec.name)}({signature}) -> Reply:"
        if len(head) > 110:
            lines = ["self", "*", *params]
            head = (f"    def {METHOD_NAMES.get(spec.name, spec.name)}(\n"
                    + "".join(f"            {p},\n" for p in lines) + "    ) -> Reply:")
        out += [head,
                *("        " + line for line in doc),
                f'        return self.request("{spec.name}", {args})', ""]
    return "\n".join(out).rstrip() + "\n"


def main(argv: list[str]) -> int:
    path = Path(argv[0] if argv else "docs/api.md")
    for target, new in ((path, render(path.read_text(encoding="utf-8"))), (CLIENT_MODULE, client_source())):
        old = target.read_text(encoding="utf-8") if target.exists() else None
        if new != old:
            target.write_text(new, encoding="utf-8")
        print(f"{target}: {'updated' if new != old else 'up to date'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
