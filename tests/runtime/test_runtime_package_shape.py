"""The cabinet's package: one command table that both sides bind, a typed client generated from
it, and imports inside the package that point one way (kernel <- service, wire below both)."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pytest

from controller.runtime.wire.api_doc import CLIENT_MODULE, METHOD_NAMES, client_source
from controller.runtime.wire.client import ControllerClient
from controller.runtime.wire.registry import COMMANDS, TABLE

REPO = Path(__file__).resolve().parents[2]
RUNTIME = REPO / "controller" / "runtime"


def test_every_command_is_a_method_of_its_owner(cabinet):
    owners = {"kernel": {"kernel": cabinet.kernel, "supervisor": cabinet.kernel.supervisor,
                         "observation": cabinet.kernel.observation, "collision": cabinet.kernel.collision_desk},
              "service": {"cabinet": cabinet, "programs": cabinet.programs, "teach": cabinet.teach,
                          "runs": cabinet.runs, "loads": cabinet.loads}}
    for spec in TABLE.values():
        owner, method = spec.handler.split(".")
        bound = getattr(owners[spec.side][owner], method)
        assert inspect.ismethod(bound), f"{spec.name}: {spec.handler} is no method"
        assert not (spec.internal and spec.name in COMMANDS), f"{spec.name}: internal commands are no API"


def test_an_internal_command_is_refused_from_a_client(cabinet):
    session = cabinet.connect()
    reply = session.command("run_steps", run=1, steps=[], exhausted=True)
    assert not reply.ok and "unknown command 'run_steps'" in reply.error


def test_the_clients_typed_methods_are_the_table():
    assert CLIENT_MODULE.read_text(encoding="utf-8") == client_source(), \
        "controller/runtime/wire/client_commands.py is stale: run python -m controller.runtime.wire.api_doc"
    for name, spec in COMMANDS.items():
        method = getattr(ControllerClient, METHOD_NAMES.get(name, name))
        params = list(inspect.signature(method).parameters)[1:]
        assert params == list(spec.args), name


def _imports(path: Path) -> list[tuple[str, bool]]:
    """The ``controller`` modules ``path`` imports, each with whether at the top level (not in a
    function and not under ``if TYPE_CHECKING``)."""
    tree = ast.parse(path.read_text())
    top = {id(node) for node in tree.body}
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        out += [(n, id(node) in top) for n in names if n.startswith("controller.")]
    return out


def _module(path: Path) -> str:
    rel = path.relative_to(REPO).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def _graph() -> dict[str, set[str]]:
    modules = {_module(p): p for p in RUNTIME.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        for target, _ in _imports(path):
            if target in modules and target != name:
                graph.setdefault(name, set()).add(target)
    return graph


def test_no_import_circle_inside_the_runtime_package():
    """Every import counts, also one inside a function or under TYPE_CHECKING: no circle at all."""
    graph = _graph()
    state: dict[str, int] = {}

    def visit(node, path):
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                raise AssertionError("import circle: " + " -> ".join(path[path.index(nxt):] + [nxt]))
            if nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])


@pytest.mark.parametrize("folder,never", [
    ("kernel", ("controller.runtime.service", "controller.language", "controller.planner", "controller.teach")),
    ("wire", ("controller.runtime.service", "controller.runtime.kernel", "controller.language",
              "controller.planner", "controller.teach")),
])
def test_a_folder_imports_only_what_runs_in_its_process(folder, never):
    found = [(p.name, target) for p in sorted((RUNTIME / folder).glob("*.py"))
             for target, _ in _imports(p) if any(target == n or target.startswith(n + ".") for n in never)]
    assert found == []
