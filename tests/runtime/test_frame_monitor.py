"""The CAN monitor of a session: the cabinet applies the session's candump filter and sends with
each state event the newest frames that passed, at most the rows asked for, with the count of
those it left out; a filter from outside is bounded and a wrong one refused where it is wrong."""

from __future__ import annotations


def frames_events(session) -> list[dict]:
    out = []
    events = session.events()
    while not events.empty():
        e = events.get_nowait()
        if e.kind == "frames":
            out.append(e.data)
    return out


def bus_tap(cabinet) -> list[dict]:
    """Every frame on the cabinet's bus from now on, as the monitor's frames read."""
    seen: list[dict] = []
    cabinet.kernel.master.add_listener(lambda m: seen.append(
        {"t": round(m.timestamp, 6), "id": m.arbitration_id, "data": m.data.hex(), "dir": "rx" if m.is_rx else "tx"}))
    return seen


def test_the_cabinet_filters_the_frames_and_sends_the_newest_with_a_left_out_count(cabinet):
    with cabinet.connect() as session:
        assert session.command("monitor_frames", on=True, filter="181:7FF, 080", rows=3).ok
        bus = bus_tap(cabinet)
        cabinet.advance(0.5)
        batches = frames_events(session)
    passing = [f for f in bus if f["id"] in (0x181, 0x080)]
    assert len(batches) >= 5 and all(1 <= len(b["frames"]) <= 3 for b in batches)
    sent = [f for b in batches for f in b["frames"]]
    assert {f["id"] for f in sent} == {0x181, 0x080}   # filtered by the cabinet, both terms
    last = batches[-1]
    k = passing.index(last["frames"][-1]) + 1
    assert last["frames"] == passing[k - 3:k]           # the newest that passed, oldest first
    assert last["passed"] == k and last["left_out"] == k - len(sent) > 0
    assert bus.index(last["frames"][-1]) + 1 <= last["seen"] <= len(bus)   # every frame on the bus counted
    assert last["filter"] == "181:7FF, 080"


def test_the_same_filter_again_keeps_the_counters_and_a_new_one_starts_them(cabinet):
    with cabinet.connect() as session:
        assert session.command("monitor_frames", on=True, filter="181", rows=2).ok
        cabinet.advance(0.2)
        before = frames_events(session)[-1]
        assert session.command("monitor_frames", on=True, filter="181", rows=5).ok   # a taller screen
        cabinet.advance(0.2)
        after = frames_events(session)
        assert after[-1]["passed"] > before["passed"] and max(len(b["frames"]) for b in after) > 2
        assert session.command("monitor_frames", on=True, filter="182", rows=5).ok
        cabinet.advance(0.1)
        new = frames_events(session)
        assert {f["id"] for b in new for f in b["frames"]} == {0x182} and new[-1]["passed"] < before["passed"]
        assert session.command("monitor_frames", on=False).ok
        cabinet.advance(0.1)
        assert frames_events(session) == []


WRONG_FILTERS = [
    ("181:7FF, 18G", "filter term 2 '18G': write hex CAN ids as id, id:mask or id~mask"),
    ("181:" + "F" * 300, "is 304 characters long; at most 256 are allowed"),
    (",".join(["181"] * 33), "the filter has 33 terms; at most 32 are allowed"),
    ("20000000:7FF", "filter term 1 '20000000:7FF': ids and masks are 0..1FFFFFFF"),
    ("-1", "filter term 1 '-1': ids and masks are 0..1FFFFFFF"),
]


def test_a_wrong_filter_or_rows_is_refused_saying_where_and_the_monitor_stays(cabinet):
    with cabinet.connect() as session:
        assert session.command("monitor_frames", on=True, filter="181", rows=4).ok
        for text, words in WRONG_FILTERS:
            reply = session.command("monitor_frames", on=True, filter=text, rows=4)
            assert not reply.ok and reply.error.startswith("monitor_frames: ") and words in reply.error, text
        for rows in (0, 501, True):
            reply = session.command("monitor_frames", on=True, rows=rows)
            assert not reply.ok and "'rows'" in reply.error, rows
        cabinet.advance(0.1)
        batches = frames_events(session)
    assert batches and {f["id"] for b in batches for f in b["frames"]} == {0x181}
    assert all(len(b["frames"]) <= 4 for b in batches)
