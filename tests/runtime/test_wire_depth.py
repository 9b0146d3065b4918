"""The wire's nesting limit: a message nested deeper than MAX_DEPTH is refused with the limit
named, whatever the brackets inside its strings, however deep an attacker nests it; one within
the limit decodes as it is."""

import json
import random

import pytest

from controller.runtime.wire.jsonrpc import MAX_DEPTH, WireError, loads


def nested(rng: random.Random, depth: int):
    """A random JSON value exactly ``depth`` levels deep (strings full of brackets and escapes):
    one spine that deep, its siblings at most three deep, so the value stays small."""
    if depth == 0:
        return rng.choice([1, -2.5, "a[{\\\"]}", '"[[', True, None])
    inner = [nested(rng, rng.randrange(0, min(depth, 3))) for _ in range(rng.randrange(0, 3))]
    inner.insert(rng.randrange(0, len(inner) + 1), nested(rng, depth - 1))
    if rng.random() < 0.5:
        return inner
    return {f"k{i}[": v for i, v in enumerate(inner)}


def test_seeded_messages_just_within_the_limit_decode_and_just_beyond_are_refused():
    rng = random.Random(20261221)
    for _ in range(300):
        depth = rng.choice([MAX_DEPTH - 1, MAX_DEPTH, MAX_DEPTH + 1, MAX_DEPTH + 5])
        value = nested(rng, depth)
        line = json.dumps(value).encode()
        if depth <= MAX_DEPTH:
            assert loads(line) == value
        else:
            with pytest.raises(WireError, match=f"deeper than {MAX_DEPTH}"):
                loads(line)


@pytest.mark.parametrize("line", [
    b"[" * 5000 + b"]" * 5000,                                # far beyond the decoder's own bound
    b"[" * 2_000_000,                                         # never closed
    b'{"a": ' * 40 + b"1" + b"}" * 40,
])
def test_an_attackers_nesting_is_refused_with_the_limit_named(line):
    with pytest.raises(WireError, match=f"deeper than {MAX_DEPTH}"):
        loads(line)


def test_brackets_inside_strings_do_not_count():
    text = json.dumps({"program": "[" * 1000 + '\\"{' * 500, "frames": [{"id": i} for i in range(500)]})
    assert loads(text.encode())["frames"][499] == {"id": 499}
