"""The virtual controller: a motion kernel (the cyclic task) and the services around it.

``VirtualController(...)`` is the cabinet (see docs/api.md and docs/architecture.md);
``controller.connect()`` gives a :class:`Session`; ``ControllerServer`` serves it on a socket
and ``ControllerClient`` talks to that.

Three folders say where their modules run: ``kernel/`` in the motion kernel's process,
``service/`` in the cabinet's service process, ``wire/`` on both ends of a connection (the
pipe to the kernel, the JSON-RPC socket to the pendant). See docs/architecture.md.
"""

import importlib

#: The public names and the module each lives in. They load on first use (PEP 562), so the
#: motion kernel's process, which imports ``controller.runtime.kernel``, never loads the
#: service side (the interpreter, the planner) through this package's ``__init__``.
_EXPORTS = {
    "VirtualController": "controller.runtime.service.cabinet",
    "ControllerServer": "controller.runtime.service.server",
    "Session": "controller.runtime.service.sessions",
    "ControllerClient": "controller.runtime.wire.client",
    "Event": "controller.runtime.wire.jsonrpc",
    "Reply": "controller.runtime.wire.jsonrpc",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'controller.runtime' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
