"""The parser: structure, precedence, and a source position on every node."""

import dataclasses
from pathlib import Path

import pytest

from controller.language import nodes as n
from controller.language import parse
from controller.language.lexer import split_lines

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


def walk(node):
    """Every node of a tree (dataclass fields, lists, dicts), parents first; a loop, not a
    recursion, so that a chain of thousands of operators is walked too."""
    todo = [node]
    while todo:
        node = todo.pop()
        if isinstance(node, n.Node):
            yield node
            todo.extend(getattr(node, f.name) for f in reversed(dataclasses.fields(node))
                        if f.name not in ("source", "lines", "syntax_errors"))
        elif isinstance(node, (list, tuple)):
            todo.extend(reversed(node))
        elif isinstance(node, dict):
            todo.extend(reversed(list(node.values())))


NAMED = {n.PointRef: "text", n.Name: "text", n.Move: "kind", n.Call: "text",
         n.SelectTool: "text", n.SelectFrame: "text", n.PointDef: "text", n.VarDecl: "text"}


def assert_positions(program: n.Program) -> int:
    lines = split_lines(program.source)
    count = 0
    for node in walk(program):
        count += 1
        assert 1 <= node.line <= max(1, len(lines)), node
        line = lines[node.line - 1] if lines else ""
        assert 1 <= node.column <= len(line) + 1, node
        attr = NAMED.get(type(node))
        if attr:
            word = getattr(node, attr)
            assert line[node.column - 1:].upper().startswith(word.upper()), (node, line)
        if isinstance(node, n.Number):
            assert line[node.column - 1].isdigit() or line[node.column - 1] == ".", (node, line)
    return count


@pytest.mark.parametrize("path", sorted(PROGRAMS.glob("*.prg")), ids=lambda p: p.name)
def test_every_node_of_the_shipped_programs_points_at_its_text(path):
    program = parse(path.read_text(encoding="utf-8"), str(path))
    assert assert_positions(program) > 10


def value(text: str):
    program = parse(f"PROGRAM t\n  VAR x = {text}\nEND\n", "t.prg")
    return program.body[0].value


def show(e) -> str:
    if isinstance(e, n.Binary):
        return f"({show(e.left)} {e.op} {show(e.right)})"
    if isinstance(e, n.Unary):
        return f"({e.op} {show(e.operand)})"
    if isinstance(e, n.Number):
        return f"{e.value:g}"
    if isinstance(e, n.Input):
        return f"DI[{show(e.index)}]"
    if isinstance(e, n.Bool):
        return "ON" if e.value else "OFF"
    return e.name


@pytest.mark.parametrize("text, tree", [
    ("1 + 2 * 3 - -4", "((1 + (2 * 3)) - (- 4))"),
    ("8 / 4 / 2", "((8 / 4) / 2)"),
    ("a MOD 3 = 0 OR b", "(((A MOD 3) = 0) OR B)"),
    ("NOT DI[1] = ON AND DI[2]", "((NOT (DI[1] = ON)) AND DI[2])"),
    ("(1 + 2) * 3 <= 9", "(((1 + 2) * 3) <= 9)"),
])
def test_precedence(text, tree):
    assert show(value(text)) == tree


def test_blocks_nest_and_remember_their_lines():
    program = parse("PROGRAM t\n  VAR n = 0\n  WHILE n < 2\n    IF DI[1] THEN\n      n = n + 1\n"
                    "    ELSE\n      n = n + 2\n    ENDIF\n  ENDWHILE\n  FOR i = 1 TO 3\n"
                    "  ENDFOR\n  LOOP 2\n  ENDLOOP\nEND\n", "t.prg")
    loop = program.body[1]
    assert isinstance(loop, n.While) and (loop.line, loop.end_line) == (3, 9)
    branch = loop.body[0]
    assert isinstance(branch, n.If) and (branch.else_line, branch.end_line) == (6, 8)
    assert [type(s) for s in program.body] == [n.VarDecl, n.While, n.For, n.Loop]


def test_keywords_and_names_are_case_insensitive():
    program = parse("program t\n  movl p1 v=100mm/s fine\nend\npoints\n  P1 = joint(0,0,0,0,30,0)\n",
                    "t.prg")
    move = program.body[0]
    assert move.kind == "MOVL" and move.targets[0].name == "P1"
    assert "P1" in program.points


def test_point_table_entries():
    program = parse("PROGRAM t\n  WAIT 1s\nEND\nPOINTS\n"
                    "  A = CART(1, 2, 3, 4, 5, -6) CONF=BUN JOINT(-1, 2, 3, 4, 5, 6.5)\n"
                    "  T = TOOL(0, 0, 100, 0, 0, 0)\n  F = FRAME(300, 0, 0, 0, 0, 90)\n", "t.prg")
    a, t, f = (program.points[k] for k in "ATF")
    assert a.kind == "POINT" and a.cart == [1, 2, 3, 4, 5, -6] and a.conf == "BUN"
    assert a.joint == [-1, 2, 3, 4, 5, 6.5]
    assert (t.kind, t.cart) == ("TOOL", [0, 0, 100, 0, 0, 0])
    assert f.kind == "FRAME" and program.point_lines == [5, 6, 7] and program.points_line == 4
