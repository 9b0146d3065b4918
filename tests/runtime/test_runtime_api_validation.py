"""Command validation and the wire format, without a cabinet behind them."""

import json

import pytest

from controller.errors import CommandError
from controller.runtime.wire.registry import COMMANDS, validate
from controller.runtime.wire.jsonrpc import Reply, Request, WireError, encode_reply, parse_request


def test_every_documented_command_is_known():
    documented = {
        "take_control", "release_control", "get_state", "get_robot", "servo_on", "servo_off", "set_mode",
        "enabling", "jog", "jog_stop", "teach", "list_programs", "read_program", "save_program",
        "check_program", "load_program", "run", "step", "hold", "continue", "stop", "set_override",
        "estop", "reset", "ack_alarm", "set_input", "inject_fault", "monitor_frames", "get_statistics",
        # the teaching tools (issue 16)
        "touch_up", "move_to_point", "step_back", "record_touch", "calibrate_tool", "calibrate_frame", "list_tools",
        "set_load",
        # collision supervision's tuning and map, load identification (issue 27)
        "set_collision_sensitivity", "collision_sensitivity", "collision_map", "identify_load",
        "load_identification", "set_collision_retract",
    }
    assert set(COMMANDS) == documented
    readonly = {n for n, s in COMMANDS.items() if not s.needs_control}
    assert {"get_state", "get_robot", "list_programs", "read_program", "record_touch", "list_tools",
            "collision_sensitivity", "collision_map"} <= readonly
    assert "jog" not in readonly and "estop" not in readonly


def test_defaults_are_filled_in():
    _, args = validate("jog", {"frame": "joint", "axis": 2, "direction": -1})
    assert args == {"frame": "joint", "axis": 2, "direction": -1, "mode": "continuous",
                    "step": None, "speed": 100.0, "tool": None, "user_frame": None}
    _, args = validate("set_override", {"percent": 50})
    assert args == {"percent": 50.0}


@pytest.mark.parametrize("cmd,args,message", [
    ("fly", {}, "unknown command 'fly'"),
    (None, {}, "'cmd' must be a command name"),
    ("jog", {"frame": "joint", "axis": 7, "direction": 1}, "frame 'joint' needs axis 1..6"),
    ("jog", {"frame": "world", "axis": 3, "direction": 1}, "needs axis one of x, y, z"),
    ("jog", {"frame": "joint", "axis": 1, "direction": 2}, "'direction' must be +1 or -1"),
    ("jog", {"frame": "joint", "axis": 1, "direction": 1, "mode": "incremental"}, "needs 'step'"),
    ("jog", {"frame": "joint", "axis": 1, "direction": 1, "step": 20}, "within 0.01..10"),
    ("jog", {"frame": "joint", "axis": 1}, "missing argument 'direction'"),
    ("jog", {"frame": "elbow", "axis": 1, "direction": 1}, "must be one of 'joint', 'world', 'tool'"),
    ("set_override", {"percent": 0}, "within 1..100"),
    ("set_override", {"percent": "fast"}, "must be float"),
    ("set_input", {"index": 1, "value": 1}, "'value' must be bool"),
    ("set_input", {"index": True, "value": True}, "'index' must be int"),
    ("estop", {"pressed": True, "hard": True}, "unknown argument(s) 'hard'"),
    ("run", [], "'args' must be an object"),
    ("check_program", {}, "exactly one of 'program'"),
    ("inject_fault", {"axis": 1, "kind": "meteor"}, "must be one of 'following_error'"),
])
def test_bad_commands_say_what_is_wrong(cmd, args, message):
    with pytest.raises(CommandError) as err:
        validate(cmd, args)
    assert message in str(err.value)


def test_wire_requests():
    assert parse_request(b'{"jsonrpc": "2.0", "id": 3, "method": "get_state"}') == Request(3, "get_state", {})

    def error(line: bytes) -> WireError:
        with pytest.raises(WireError) as err:
            parse_request(line)
        return err.value

    e = error(b'{"jsonrpc": "2.0", "id": 4, "method": "jog", "params": {}, "x": 1}')
    assert e.request_id == 4 and "unknown request field(s) 'x'" in str(e)
    assert "malformed JSON at line 1 column" in str(error(b'{"id": 1, "method": '))
    assert "must be a JSON object" in str(error(b"[1, 2]"))
    assert "has no method" in str(error(b'{"jsonrpc": "2.0", "id": 9}'))
    assert error(b'{"jsonrpc": "2.0", "id": 9}').request_id == 9
    assert "not UTF-8" in str(error(b'{"id": "\xff"}'))


def test_reply_wire_form():
    assert json.loads(encode_reply(5, Reply.success({"a": 1}))) == {"jsonrpc": "2.0", "id": 5, "result": {"a": 1}}
    assert json.loads(encode_reply(None, Reply.failure("no"))) == {
        "jsonrpc": "2.0", "id": None, "error": {"code": -32001, "message": "no"}}


def test_the_api_docs_command_table_is_the_registry():
    from pathlib import Path

    from controller.runtime.wire.api_doc import render

    page = Path(__file__).resolve().parents[2] / "docs" / "api.md"
    text = page.read_text(encoding="utf-8")
    assert render(text) == text, "docs/api.md is stale: run python -m controller.runtime.wire.api_doc"
    for name in COMMANDS:
        assert f"| `{name}` |" in text


@pytest.mark.parametrize("args,message", [
    ({"percent": float("nan")}, "must be a finite number"),
    ({"percent": float("inf")}, "must be a finite number"),
    ({"percent": 10**400}, "too large"),
])
def test_non_finite_numbers_are_refused(args, message):
    with pytest.raises(CommandError) as err:
        validate("set_override", args)
    assert message in str(err.value)


def test_the_wire_refuses_nan_deep_nesting_and_odd_ids():
    for line, message in [
        (b'{"jsonrpc": "2.0", "id": 1, "method": "set_override", "params": {"percent": NaN}}', "not a JSON number"),
        (b'{"jsonrpc": "2.0", "id": 1, "method": "x", "params": {"a": Infinity}}', "not a JSON number"),
        (b'{"jsonrpc": "2.0", "id": 1, "method": "x", "params": ' + b"[" * 100000 + b"]" * 100000 + b"}", "nested deeper"),
        (b'{"jsonrpc": "2.0", "id": NaN, "method": "get_state"}', "not a JSON number"),
        (b'{"jsonrpc": "2.0", "id": 1e400, "method": "get_state"}', "'id' must be"),
        (b'{"jsonrpc": "2.0", "id": ' + b"9" * 5000 + b', "method": "get_state"}', "malformed JSON"),
    ]:
        with pytest.raises(WireError) as err:
            parse_request(line)
        assert message in str(err.value), (line[:60], str(err.value))
