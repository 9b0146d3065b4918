"""The cabinet's wire format, one module for server, client and pendant: JSON-RPC 2.0 over lines.

Framing: one JSON object per line (``\\n``-terminated UTF-8), at most :data:`MAX_LINE` bytes.
Envelope: JSON-RPC 2.0, so any JSON-RPC client can talk to the cabinet:

- request ``{"jsonrpc": "2.0", "id": 7, "method": "jog", "params": {...}}``
- result ``{"jsonrpc": "2.0", "id": 7, "result": {...}}``
- error ``{"jsonrpc": "2.0", "id": 7, "error": {"code": -32001, "message": "what and how to fix"}}``
- event (a notification, no id) ``{"jsonrpc": "2.0", "method": "state", "params": {...}}``

Parsing is strict where a careless or hostile client could hurt: ``NaN``/``Infinity`` literals
are refused, nesting is limited to :data:`MAX_DEPTH`, an ``id`` must be a string of at most 64
characters, an integer of at most 15 digits, or null. :class:`Reply` and :class:`Event` are the
typed objects both ends use.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

#: Longest request or message line [bytes] (a saved program travels in one line).
MAX_LINE = 4 * 1024 * 1024
#: Deepest nesting of arrays and objects in a request.
MAX_DEPTH = 32
#: Longest string id, largest integer id.
MAX_ID_CHARS = 64
MAX_ID_INT = 10**15

# JSON-RPC 2.0 error codes (the -32000..-32099 range is for the application).
PARSE_ERROR = -32700
INVALID_REQUEST = -32600
METHOD_NOT_FOUND = -32601
INVALID_PARAMS = -32602
INTERNAL_ERROR = -32603
REFUSED = -32001        # the cabinet refuses the command now (state, mode, control...)
LIMIT = -32002          # a size or rate limit of the server
AUTH = -32003           # no or wrong token


class WireError(Exception):
    """A message that breaks the wire format; ``code`` is its JSON-RPC error code."""

    def __init__(self, code: int, message: str, request_id: Any = None):
        super().__init__(message)
        self.code = code
        self.request_id = request_id


@dataclass(frozen=True)
class Reply:
    """The answer to one command: ``ok`` and ``data``, or ``ok: false`` and an ``error`` text."""

    ok: bool
    data: dict = field(default_factory=dict)
    error: str | None = None
    code: int = 0

    @staticmethod
    def success(data: dict | None = None) -> "Reply":
        return Reply(True, data or {}, None)

    @staticmethod
    def failure(error: str, code: int = REFUSED) -> "Reply":
        return Reply(False, {}, error, code)


@dataclass(frozen=True)
class Event:
    """Something the controller tells every session: ``kind`` is state, alarm, log or frames."""

    kind: str
    data: Any


@dataclass(frozen=True)
class Request:
    """One parsed request line."""

    id: Any
    method: str
    params: dict


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a JSON number: send finite numbers only")


def _depth_ok(value: Any) -> bool:
    """Whether a decoded message's arrays and objects nest at most MAX_DEPTH deep.

    Walked over the containers only, after the C decoder (which refuses runaway nesting itself,
    as a RecursionError): a long line of flat records (a client's stream of bus frames) costs a
    look at each record, not a Python step per character of the line."""
    stack = [(value, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            return False
        children = node.values() if isinstance(node, dict) else node
        for child in children:
            if isinstance(child, (dict, list)):
                stack.append((child, depth + 1))
    return True


def _too_deep() -> WireError:
    return WireError(PARSE_ERROR, f"JSON nested deeper than {MAX_DEPTH} levels: flatten the request")


def loads(line: bytes | str) -> Any:
    """Decode one line strictly (UTF-8, no NaN/Infinity, bounded nesting); raises WireError."""
    if isinstance(line, bytes):
        if len(line) > MAX_LINE:
            raise WireError(LIMIT, f"message longer than {MAX_LINE} bytes: split it or send less")
        try:
            text = line.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise WireError(PARSE_ERROR, f"message is not UTF-8 (byte {exc.start}): send UTF-8 JSON, "
                                         "one object per line") from None
    else:
        text = line
    try:
        value = json.loads(text, parse_constant=_reject_constant)
    except RecursionError:
        raise _too_deep() from None
    except json.JSONDecodeError as exc:
        raise WireError(PARSE_ERROR, f"malformed JSON at line {exc.lineno} column {exc.colno}: {exc.msg}; "
                                     'send one object per line like {"jsonrpc": "2.0", "id": 1, '
                                     '"method": "get_state"}') from None
    except ValueError as exc:
        raise WireError(PARSE_ERROR, f"malformed JSON: {exc}") from None
    if isinstance(value, (dict, list)) and text.count("[") + text.count("{") > MAX_DEPTH \
            and not _depth_ok(value):
        raise _too_deep()
    return value


def _check_id(rid: Any) -> Any:
    if rid is None:
        return None
    if isinstance(rid, bool) or not isinstance(rid, (int, str)):
        raise WireError(INVALID_REQUEST, f"'id' must be an integer, a string or null, got {type(rid).__name__}")
    if isinstance(rid, int) and abs(rid) >= MAX_ID_INT:
        raise WireError(INVALID_REQUEST, f"'id' must have at most 15 digits")
    if isinstance(rid, str) and len(rid) > MAX_ID_CHARS:
        raise WireError(INVALID_REQUEST, f"'id' must be at most {MAX_ID_CHARS} characters")
    return rid


def parse_request(line: bytes | str) -> Request:
    """A :class:`Request` from one line; raises :class:`WireError` saying what is wrong."""
    msg = loads(line)
    if not isinstance(msg, dict):
        raise WireError(INVALID_REQUEST, f"a request must be a JSON object, got {type(msg).__name__}")
    rid = _check_id(msg.get("id"))
    extra = sorted(set(msg) - {"jsonrpc", "id", "method", "params"})
    if extra:
        shown = ", ".join(repr(e if len(e) <= 40 else e[:40] + "...") for e in extra[:5])
        raise WireError(INVALID_REQUEST, f"unknown request field(s) {shown}: use jsonrpc, id, method, params", rid)
    if msg.get("jsonrpc") != "2.0":
        raise WireError(INVALID_REQUEST, 'a request needs "jsonrpc": "2.0" (JSON-RPC 2.0)', rid)
    method = msg.get("method")
    if not isinstance(method, str) or not method:
        raise WireError(INVALID_REQUEST, 'request has no method name: add e.g. "method": "get_state"', rid)
    params = msg.get("params", {})
    if params is None:
        params = {}
    if not isinstance(params, dict):
        raise WireError(INVALID_PARAMS, f"{method[:40]}: 'params' must be an object of named arguments, "
                        f"got {type(params).__name__}", rid)
    return Request(rid, method, params)


def dumps(message: dict) -> bytes:
    """One message as a line (finite numbers only: a NaN is a bug, never sent)."""
    return (json.dumps(message, separators=(",", ":"), allow_nan=False) + "\n").encode("utf-8")


def encode_request(rid: Any, method: str, params: dict) -> bytes:
    return dumps({"jsonrpc": "2.0", "id": rid, "method": method, "params": params})


def encode_reply(rid: Any, reply: Reply) -> bytes:
    if reply.ok:
        return dumps({"jsonrpc": "2.0", "id": rid, "result": reply.data})
    return dumps({"jsonrpc": "2.0", "id": rid, "error": {"code": reply.code or REFUSED, "message": reply.error}})


def encode_result(data: Any) -> bytes:
    """A reply's result alone, for :func:`encode_reply_with` (a result many replies share)."""
    return json.dumps(data, separators=(",", ":"), allow_nan=False).encode("utf-8")


def encode_reply_with(rid: Any, result: bytes) -> bytes:
    """The same bytes as ``encode_reply(rid, Reply.success(data))`` with ``result`` =
    ``encode_result(data)``: the shared part is not encoded again."""
    return b'{"jsonrpc":"2.0","id":' + json.dumps(rid).encode("utf-8") + b',"result":' + result + b"}\n"


def encode_event(event: Event) -> bytes:
    return dumps({"jsonrpc": "2.0", "method": event.kind, "params": event.data})


def decode_message(msg: dict) -> tuple[str, Any, Any]:
    """What a client received: ``("reply", id, Reply)`` or ``("event", None, Event)``."""
    if "method" in msg and "id" not in msg:
        return "event", None, Event(msg["method"], msg.get("params"))
    if "error" in msg:
        err = msg.get("error") or {}
        text = err.get("message") if isinstance(err, dict) else str(err)
        code = err.get("code", REFUSED) if isinstance(err, dict) else REFUSED
        return "reply", msg.get("id"), Reply(False, {}, str(text), int(code) if isinstance(code, int) else REFUSED)
    result = msg.get("result")
    return "reply", msg.get("id"), Reply(True, result if isinstance(result, dict) else {}, None)


class LineBuffer:
    """Split a byte stream into lines of at most ``max_line`` bytes.

    :meth:`feed` returns the complete lines; a line that grows past the limit is dropped whole
    (reported once by :attr:`overflowed`) and reading resynchronises at the next newline.
    Work is linear in the bytes fed.
    """

    def __init__(self, max_line: int = MAX_LINE):
        self.max_line = max_line
        self._parts: list[bytes] = []
        self._size = 0
        self._skipping = False
        self.overflowed = 0

    def feed(self, chunk: bytes) -> list[bytes]:
        lines = []
        start = 0
        while True:
            end = chunk.find(b"\n", start)
            if end < 0:
                rest = chunk[start:]
                if not self._skipping and rest:
                    self._size += len(rest)
                    if self._size > self.max_line:
                        self._skipping = True
                        self.overflowed += 1
                        self._parts, self._size = [], 0
                    else:
                        self._parts.append(rest)
                return lines
            piece = chunk[start:end]
            if self._skipping:
                self._skipping = False
            elif self._size + len(piece) > self.max_line:
                self.overflowed += 1
            else:
                self._parts.append(piece)
                line = b"".join(self._parts)
                if line.strip():
                    lines.append(line)
            self._parts, self._size = [], 0
            start = end + 1
