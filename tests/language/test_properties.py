"""Property tests: whatever the text, the parser and checker answer with ProgramErrors that
point into it, never with another exception; the text survives unchanged."""

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from controller.errors import MoreErrors, ProgramError
from controller.language import Interpreter, IOState, ProgramLibrary, check_text
from controller.language.interpreter import dry_run
from controller.language.lexer import split_lines
from controller.robot import load_robot
from test_parser import assert_positions

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"
SHIPPED = {p.stem: p.read_text(encoding="utf-8") for p in sorted(PROGRAMS.glob("*.prg"))}
ROBOT = load_robot("sr4c")
LIBRARY = ProgramLibrary(PROGRAMS, ROBOT)

WORDS = ["PROGRAM", "END", "POINTS", "MOVJ", "MOVL", "MOVC", "MOVS", "SET", "WAIT", "SPEED",
         "TOOL", "FRAME", "CALL", "VAR", "IF", "THEN", "ELSE", "ENDIF", "WHILE", "ENDWHILE",
         "FOR", "TO", "STEP", "ENDFOR", "LOOP", "ENDLOOP", "AND", "OR", "NOT", "MOD", "ON", "OFF",
         "DI", "DO", "TIMEOUT", "TIMEDOUT", "OFFS", "CART", "JOINT", "CONF", "FINE", "V", "VJ",
         "Z", "ACC", "MODE", "CONTROL", "P1", "P2", "HOME", "n", "i", "pick_place", "GRIP",
         "TOOL0", "WORLD", "ABS", "SQRT", "ROUND", "MIN", "FUN", "BDF"]
PUNCT = ["=", "(", ")", "[", "]", ",", "+", "-", "*", "/", "<", ">", "<=", ">=", "<>", ";", "%"]
NUMBERS = ["0", "1", "16", "17", "-5", "420", "715", "0.5", "1e3", "1e999", "100mm/s", "20%",
           "5mm", "0.5s", "250ms", "2sec", "3m/s", ".5", "9" * 30]
TOKEN = st.one_of(st.sampled_from(WORDS), st.sampled_from(PUNCT), st.sampled_from(NUMBERS),
                  st.text(alphabet="abcXYZ_09#$@\t\u00e9\u2028\x85", min_size=1, max_size=3))
LINE = st.lists(TOKEN, max_size=10).map(" ".join)
BREAK = st.sampled_from(["\n", "\r\n", "\r"])


@st.composite
def programs(draw):
    """Text shaped like a program (PROGRAM ... END POINTS ...) with random lines inside."""
    body = draw(st.lists(LINE, max_size=12))
    points = draw(st.lists(LINE, max_size=4))
    parts = ([draw(st.sampled_from(["PROGRAM t", "PROGRAM", "program T", ""]))] + body
             + [draw(st.sampled_from(["END", "", "ENDIF"]))]
             + (["POINTS"] + points if draw(st.booleans()) else []))
    brk = draw(BREAK)
    return brk.join(parts) + draw(st.sampled_from(["", brk]))


@st.composite
def mutated(draw):
    """A shipped program with a few random edits: characters, tokens or whole lines."""
    name = draw(st.sampled_from(sorted(SHIPPED)))
    text = SHIPPED[name]
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["delete", "insert", "line_drop", "line_dup", "swap", "token"]))
        lines = text.split("\n")
        if kind in ("delete", "insert") and text:
            i = draw(st.integers(0, len(text) - 1))
            j = min(len(text), i + draw(st.integers(1, 6)))
            insert = draw(TOKEN) if kind == "insert" else ""
            text = text[:i] + insert + text[j:]
        elif kind == "line_drop" and len(lines) > 1:
            del lines[draw(st.integers(0, len(lines) - 1))]
            text = "\n".join(lines)
        elif kind == "line_dup":
            i = draw(st.integers(0, len(lines) - 1))
            lines.insert(i, lines[i])
            text = "\n".join(lines)
        elif kind == "swap" and len(lines) > 1:
            i, j = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
        elif kind == "token":
            i = draw(st.integers(0, len(lines) - 1))
            words = lines[i].split(" ")
            words[draw(st.integers(0, len(words) - 1))] = draw(TOKEN)
            lines[i] = " ".join(words)
            text = "\n".join(lines)
    return name, text


def assert_errors_point_into(text: str, errors: list[ProgramError], file: str = "t.prg") -> None:
    lines = split_lines(text)
    for e in errors:
        assert isinstance(e, ProgramError)
        assert e.file == file
        if not lines:
            assert (e.line, e.column) == (1, 1)
            continue
        assert 1 <= e.line <= len(lines), e
        assert 1 <= e.column <= len(lines[e.line - 1]) + 1, e
        # "and N more errors" has no line of its own; every other error shows its line
        assert e.source_line == ("" if isinstance(e, MoreErrors) else lines[e.line - 1])
        assert str(e).startswith(f"{file}:{e.line}:{e.column}: ")


def check_and_run(text: str, file: str = "t.prg") -> None:
    program, errors = check_text(text, file, ROBOT, LIBRARY)
    assert program.source == text                       # nothing of the text is lost
    assert_errors_point_into(text, errors, file)
    assert_positions(program)                           # every node points into the text
    if not errors:
        # A clean program runs without any exception but ProgramError.
        try:
            dry_run(Interpreter(program, ROBOT, LIBRARY, step_limit=2000), max_actions=300)
        except ProgramError as exc:
            assert exc.line >= 1 and exc.column >= 1


FAST = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@FAST
@given(st.text(max_size=200))
def test_any_text_gives_only_program_errors(text):
    check_and_run(text)


@FAST
@given(programs())
def test_program_shaped_text_gives_only_program_errors(text):
    check_and_run(text)


@FAST
@given(mutated())
def test_mutated_programs_give_only_program_errors(named):
    name, text = named
    check_and_run(text, f"{name}.prg")


def test_deep_nesting_is_an_error_not_a_crash():
    text = "PROGRAM t\n  VAR n = " + "(" * 5000 + "1" + ")" * 5000 + "\n" + \
        "  IF ON THEN\n" * 200 + "  ENDIF\n" * 200 + "END\n"
    _, errors = check_text(text, "t.prg", ROBOT)
    assert_errors_point_into(text, errors)
    messages = {e.message.split(":")[0] for e in errors}
    assert "expression nested deeper than 64 levels" in messages
    assert "blocks nested deeper than 32" in messages


# --- valid programs: the interpreter runs them and fails only with ProgramError ----------------

VALID_POINTS = ("  HOME = JOINT(0, 0, 0, 0, 30, 0)\n  A = CART(380, -220, 300, 180, 0, 0)\n"
                "  B = CART(380, 220, 300, 180, 0, 90) CONF=FUN\n  G = TOOL(0, 0, 50, 0, 0, 0)\n")
NUMBER = st.integers(-20, 20).map(str) | st.sampled_from(["0.5", "2.25", "1e3"])


def expressions(names: list[str]):
    leaf = NUMBER | (st.sampled_from(names) if names else NUMBER)
    return st.recursive(
        leaf,
        lambda inner: st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "MOD"]), inner)
        .map(lambda t: f"({t[0]} {t[1]} {t[2]})")
        | inner.map(lambda e: f"ABS({e})") | inner.map(lambda e: f"-{e}"),
        max_leaves=6)


def conditions(names: list[str]):
    expr = expressions(names)
    comparison = st.tuples(expr, st.sampled_from(["<", ">", "=", "<>", "<=", ">="]), expr) \
        .map(" ".join)
    return comparison | st.integers(1, 16).map(lambda i: f"DI[{i}]") | st.sampled_from(
        ["ON", "OFF", "TIMEDOUT"])


@st.composite
def valid_programs(draw):
    names = ["x", "y"]
    lines = ["PROGRAM v", "  VAR x = 1", "  VAR y = 0"]

    def body(depth: int, indent: str) -> None:
        for _ in range(draw(st.integers(1, 4))):
            kind = draw(st.sampled_from(["move", "set", "wait", "assign", "if", "while", "for",
                                         "loop", "speed", "tool"] if depth < 3 else
                                        ["move", "set", "wait", "assign"]))
            e, c = expressions(names), conditions(names)
            if kind == "move":
                lines.append(indent + draw(st.sampled_from([
                    "MOVJ HOME VJ=50%", "MOVL A V=200mm/s Z=5mm", "MOVJ B VJ=(10 + 5)% FINE",
                    "MOVL OFFS(A, 0, 0, 20) V=100mm/s", "MOVC A B V=100mm/s"])))
            elif kind == "set":
                lines.append(indent + f"SET DO[{draw(st.integers(1, 16))}]={draw(c)}")
            elif kind == "wait":
                lines.append(indent + draw(st.sampled_from(
                    ["WAIT 0.1s", "WAIT 5ms", "WAIT DI[1]=ON TIMEOUT=1s", "WAIT DI[2] OR DI[3]"])))
            elif kind == "assign":
                lines.append(indent + f"{draw(st.sampled_from(names))} = {draw(e)}")
            elif kind == "speed":
                lines.append(indent + f"SPEED {draw(st.integers(1, 100))}%")
            elif kind == "tool":
                lines.append(indent + draw(st.sampled_from(["TOOL G", "TOOL TOOL0"])))
            elif kind == "if":
                lines.append(indent + f"IF {draw(c)} THEN")
                body(depth + 1, indent + "  ")
                if draw(st.booleans()):
                    lines.append(indent + "ELSE")
                    body(depth + 1, indent + "  ")
                lines.append(indent + "ENDIF")
            elif kind == "while":
                lines.append(indent + f"WHILE {draw(c)}")
                body(depth + 1, indent + "  ")
                lines.append(indent + "ENDWHILE")
            elif kind == "for":
                lines.append(indent + f"FOR i = {draw(e)} TO {draw(e)}")
                body(depth + 1, indent + "  ")
                lines.append(indent + "ENDFOR")
            else:
                lines.append(indent + f"LOOP {draw(st.integers(0, 3))}")
                body(depth + 1, indent + "  ")
                lines.append(indent + "ENDLOOP")

    body(0, "  ")
    return "\n".join(lines + ["END", "POINTS"]) + "\n" + VALID_POINTS


@FAST
@given(valid_programs(), st.lists(st.booleans(), min_size=16, max_size=16))
def test_generated_programs_run_or_stop_with_a_program_error(text, inputs):
    program, errors = check_text(text, "v.prg", ROBOT, LIBRARY)
    assert_errors_point_into(text, errors, "v.prg")
    if errors:
        return
    interp = Interpreter(program, ROBOT, LIBRARY, step_limit=500)
    lines = split_lines(text)
    try:
        count = 0
        while interp.next(IOState(inputs=tuple(inputs))) is not None and count < 200:
            count += 1
            assert 1 <= interp.line <= len(lines) and len(interp.stack) == 1
    except ProgramError as exc:
        assert 1 <= exc.line <= len(lines) and exc.source_line == lines[exc.line - 1]


@st.composite
def stretched(draw):
    """A shipped program with a long chain, a deep nesting or a long run of one character put
    after one of its '=' (issue 12: chains of ~1,100 terms, deep nesting, 10,000 é)."""
    name = draw(st.sampled_from(sorted(SHIPPED)))
    text = SHIPPED[name]
    count = draw(st.sampled_from([2, 63, 64, 65, 1_100, 3_000]))
    kind = draw(st.sampled_from(["chain", "and", "parens", "not", "minus", "abs", "run"]))
    inner = {"chain": " + ".join(["1"] * count), "and": " AND ".join(["ON"] * count),
             "parens": "(" * count + "1" + ")" * count, "not": "NOT " * count + "ON",
             "minus": "-" * count + "1", "abs": "ABS(" * count + "1" + ")" * count,
             "run": draw(st.sampled_from(["\u00e9", "x", "#", "%", "9"])) * count}[kind]
    places = [i + 1 for i, ch in enumerate(text) if ch == "="]
    i = draw(st.sampled_from(places))
    return name, text[:i] + " " + inner + " " + text[i:]


@FAST
@given(stretched())
def test_long_chains_and_deep_nesting_give_only_program_errors(named):
    name, text = named
    check_and_run(text, f"{name}.prg")
