"""Hostile program text (issue 12, items 7, 8, 10, 11): long lines full of errors, long
operator chains, deep nesting, other line breaks in files that are not UTF-8, temporary files
of interrupted saves, and the limits of limits.py, each refused with a clear error."""

from __future__ import annotations

import os
import time

import pytest

from controller.errors import MoreErrors, ProgramError
from controller.language import Interpreter, ProgramLibrary, check_text
from controller.language.files import read_text, write_atomic
from controller.language.interpreter import dry_run
from controller.language.limits import (ERROR_WINDOW, MAX_ERRORS, MAX_EXPR_DEPTH, MAX_LINE_CHARS,
                                        MAX_TEXT_CHARS)
from controller.robot import load_robot

ROBOT = load_robot("sr4c")


def run_vars(text: str) -> dict:
    """Check ``text`` (no error expected), run it, and return its variables at the end."""
    program, errors = check_text(text, "t.prg", ROBOT)
    assert errors == []
    interp = Interpreter(program, ROBOT)
    dry_run(interp)
    return interp._frames[0].vars if interp._frames else {}


# --- item 7: a long line full of errors costs its length, not its square ---------------------

def test_nine_thousand_bad_characters_give_the_first_errors_and_a_count():
    text = "PROGRAM t\n  WAIT 1s\n  " + "\u00e9 " * 9_000 + "\nEND\n"
    _, errors = check_text(text, "t.prg")
    assert len(errors) == MAX_ERRORS + 1
    assert [e.column for e in errors[:3]] == [3, 5, 7]
    more = errors[-1]
    assert isinstance(more, MoreErrors) and more.count == 9_000 - MAX_ERRORS
    assert (more.line, more.column) == (3, 3 + 2 * MAX_ERRORS)
    assert str(more) == (f"t.prg:3:{3 + 2 * MAX_ERRORS}: and {9_000 - MAX_ERRORS} more errors "
                         "not shown: correct the ones above and check again")
    # each error prints a window of the line, not the whole of it
    for e in errors[:-1]:
        assert len(str(e)) < 2 * ERROR_WINDOW + len(e.location) + len(e.message) + 20


def test_a_run_of_one_bad_character_is_one_error():
    text = "PROGRAM t\n  " + "\u00e9" * 10_000 + "\n  WAIT 1s %%%\n  VAR x = ..5\nEND\n"
    _, errors = check_text(text, "t.prg")
    assert [(e.line, e.column, e.message.split(":")[0]) for e in errors] == [
        (2, 3, "unexpected character 'é' (10000 in a row)"),
        (3, 11, "'%' must follow a number with no space, as in VJ=20%"),
        (4, 11, "unexpected character '.'")]      # then .5 is the number


def test_an_error_in_a_long_line_shows_a_window_with_the_caret_under_the_mistake():
    line = "  VAR x = " + "1 + " * 2000 + "y"
    text = f"PROGRAM t\n{line}\nEND\n"
    _, errors = check_text(text, "t.prg")
    assert [(e.line, e.column) for e in errors] == [(2, len(line))]
    head, shown, caret = str(errors[0]).split("\n")
    assert head == f"t.prg:2:{len(line)}: undefined variable 'y': declare it first with VAR y = 0"
    assert shown.startswith("    ...") and len(shown) <= 4 + 3 + ERROR_WINDOW
    assert shown[caret.index("^")] == "y"
    assert errors[0].source_line == line            # the API still gets the whole line


def test_a_message_quoting_a_huge_token_prints_its_start_and_its_end():
    text = "PROGRAM t\n  WAIT " + "9" * 5000 + "s\nEND\n"
    _, errors = check_text(text, "t.prg")
    assert len(errors) == 1 and len(errors[0].message) > 5000
    head = str(errors[0]).split("\n")[0]
    assert head.startswith("t.prg:2:8: number 999") and head.endswith("999 is too large")
    assert " ... " in head and len(head) < 6 * ERROR_WINDOW


def test_a_short_line_is_shown_whole_as_before():
    _, errors = check_text("PROGRAM t\n  MOVEL P1\nEND\n", "t.prg")
    assert str(errors[0]).split("\n")[1:] == ["      MOVEL P1", "      ^"]


# --- item 8: operator chains are evaluated in a loop, nesting is limited -----------------------

def test_an_operator_chain_of_1100_terms_checks_and_runs():
    sum_line = "  VAR s = " + " + ".join(["1"] * 1100)
    cond = " AND ".join(["s > 1"] * 1100)
    text = (f"PROGRAM t\n{sum_line}\n  VAR ok = 0\n  IF {cond} THEN\n    ok = 1\n  ENDIF\n"
            f"  VAR d = 1000 - {' - '.join(['1'] * 1100)}\n  WAIT (s - 1099)s\nEND\n")
    assert run_vars(text) == {"S": 1100.0, "OK": 1.0, "D": -100.0}


def test_errors_inside_a_long_chain_are_found_at_their_place():
    terms = ["1"] * 1100
    terms[700] = "ON"
    line = "  VAR s = " + " + ".join(terms)
    _, errors = check_text(f"PROGRAM t\n{line}\nEND\n", "t.prg")
    assert [(e.column, e.message) for e in errors] == [
        (line.index("ON") + 1, "'+' needs numbers, found a condition")]


@pytest.mark.parametrize("expr, token", [
    ("-" * 2000 + "1", "-"),
    ("NOT " * 2000 + "ON", "NOT"),
    ("ABS(" * 2000 + "1" + ")" * 2000, "ABS"),
    ("1 + 2 * (" * 1000 + "1" + ")" * 1000, "("),
    ("1 OR 2 AND 3 < 4 + 5 * (" * 50 + "1" + ")" * 50, "("),
], ids=["signs", "NOT", "functions", "parentheses", "precedence levels"])
def test_deep_nesting_is_a_clear_error_at_its_position(expr, token):
    line = f"  VAR x = {expr}"
    _, errors = check_text(f"PROGRAM t\n{line}\nEND\n", "t.prg", ROBOT)
    assert len(errors) == 1
    e = errors[0]
    assert e.message == (f"expression nested deeper than {MAX_EXPR_DEPTH} levels: split it "
                         "with a VAR")
    assert e.line == 2 and 10 < e.column < len(line) and line[e.column - 1:].startswith(token)


def test_nesting_up_to_the_limit_is_fine():
    depth = MAX_EXPR_DEPTH - 2
    text = f"PROGRAM t\n  VAR x = {'(' * depth}2{')' * depth} * 3\nEND\n"
    assert run_vars(text) == {"X": 6.0}


# --- the limits ------------------------------------------------------------------------------

def test_a_line_longer_than_the_limit_is_one_error_and_the_rest_is_checked():
    line = "  VAR x = " + "1 + " * (MAX_LINE_CHARS // 4) + "1"
    text = f"PROGRAM t\n{line}\n  MOVEL P1\nEND\n"
    _, errors = check_text(text, "t.prg")
    assert [(e.line, e.column) for e in errors] == [(2, MAX_LINE_CHARS + 1), (3, 3)]
    assert errors[0].message == (f"line 2 has {len(line)} characters, more than the "
                                 f"{MAX_LINE_CHARS} a line may have: split it (a VAR can hold "
                                 "part of an expression)")


def test_a_text_larger_than_the_limit_is_refused_as_a_whole(tmp_path):
    text = "PROGRAM t\n" + "  WAIT 1s\n" * (MAX_TEXT_CHARS // 10) + "END\n"
    program, errors = check_text(text, "t.prg")
    assert program.source == text
    assert [(e.line, e.column) for e in errors] == [(1, 1)]
    assert errors[0].message.startswith(f"the program has {len(text)} characters, more than the "
                                        f"{MAX_TEXT_CHARS} a program may have")
    path = tmp_path / "big.prg"
    path.write_bytes(b"PROGRAM big\n" + b";" * (4 * MAX_TEXT_CHARS + 10) + b"\nEND\n")
    with pytest.raises(ProgramError, match="larger than a program may be"):
        read_text(path)


def test_errors_of_parser_and_checker_together_are_limited_too():
    # 150 syntax errors, then 150 checker errors (undefined points)
    body = "  MOVEL P1\n" * 150 + "  MOVL NOPE V=100mm/s\n" * 150
    _, errors = check_text(f"PROGRAM t\n{body}END\n", "t.prg")
    assert len(errors) == MAX_ERRORS + 1
    assert isinstance(errors[-1], MoreErrors) and errors[-1].count == 300 - MAX_ERRORS
    assert [e.line for e in errors[:-1]] == list(range(2, 2 + MAX_ERRORS))


def test_cli_counts_every_error_and_shows_the_first(tmp_path, capsys):
    from controller.cli import main

    path = tmp_path / "t.prg"
    path.write_text("PROGRAM t\n" + "  MOVEL P1\n" * 250 + "END\n")
    assert main(["check", str(path)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[-1] == f"{path}: 250 errors"
    assert err[-2] == (f"{path}:{2 + MAX_ERRORS}:3: and 150 more errors not shown: correct the "
                       "ones above and check again")


# --- item 10: files that are not UTF-8, with CR or CRLF line breaks ----------------------------

@pytest.mark.parametrize("brk", [b"\r", b"\r\n", b"\n"])
def test_a_bad_byte_is_reported_where_the_lexer_would_put_it(tmp_path, brk):
    path = tmp_path / "t.prg"
    path.write_bytes(brk.join([b"PROGRAM t", b"  WAIT 1s", b"  ; caf\xe9", b"END", b""]))
    with pytest.raises(ProgramError) as info:
        read_text(path)
    e = info.value
    assert (e.line, e.column) == (3, 8)
    assert e.source_line == "  ; caf\ufffd"
    assert "not UTF-8" in e.message and "0xE9" in e.message


def test_lines_with_cr_breaks_get_their_errors_on_the_right_line(tmp_path):
    path = tmp_path / "t.prg"
    path.write_bytes(b"PROGRAM t\r  WAIT 1s\r\n  MOVEL P1\rEND\r")
    _, errors = check_text(read_text(path), str(path))
    assert [(e.line, e.column, e.source_line) for e in errors] == [(3, 3, "  MOVEL P1")]


# --- item 11: temporary files of interrupted saves ---------------------------------------------

def _age(path, seconds: float = 3600) -> None:
    past = time.time() - seconds
    os.utime(path, (past, past), follow_symlinks=False)


def test_opening_the_folder_removes_what_interrupted_saves_left(tmp_path):
    write_atomic(tmp_path / "pick.prg", "PROGRAM pick\nEND\n")
    stale = [tmp_path / ".pick.prg.k2j_9x0a.tmp", tmp_path / ".other.prg.abcdefgh.tmp"]
    for p in stale:
        p.write_text("PROGRAM pick\n  WAI")          # cut off by a kill -9
        _age(p)
    keep = [tmp_path / ".pick.prg.young123.tmp",          # a save that may still be running
            tmp_path / "pick.prg.abcdefgh.tmp",           # no leading dot: not ours
            tmp_path / ".pick.txt.abcdefgh.tmp",          # not a program's
            tmp_path / ".pick.prg.abcdefgh.tmp.bak",
            tmp_path / ".pick.prg.ABCDEFGH.tmp",          # mkstemp writes lower case
            tmp_path / "notes.tmp"]
    for p in keep:
        p.write_text("mine")
    for p in keep[1:]:
        _age(p)
    folder = tmp_path / ".dir.prg.abcdefgh.tmp"            # a folder of that name
    folder.mkdir()
    link = tmp_path / ".link.prg.abcdefgh.tmp"            # a link: its target is not ours
    target = tmp_path / "target.txt"
    target.write_text("precious")
    link.symlink_to(target)
    _age(link)

    library = ProgramLibrary(tmp_path)
    assert sorted(library.removed) == sorted(stale)
    assert not any(p.exists() for p in stale)
    assert all(p.exists() for p in keep) and folder.is_dir() and link.is_symlink()
    assert target.read_text() == "precious"
    assert library.names() == ["pick"] and (tmp_path / "pick.prg").read_text().endswith("END\n")
