"""The socketcand bridge served in this process, reached by python-can's own socketcand client
and by hand-written protocol clients (what a C master or a hostile peer would send)."""

from __future__ import annotations

import math
import os
import random
import socket
import time

import can
import pytest

from controller.canbridge import Limits, SocketcandServer
from controller.errors import BusConfigError


def frame(can_id, data=b"", extended=False, **kw):
    return can.Message(arbitration_id=can_id, data=data, is_extended_id=extended, **kw)


def eventually(condition, timeout=5.0) -> bool:
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            return False
        time.sleep(0.001)
    return True


def received(bus, n, timeout=5.0):
    out = []
    while len(out) < n:
        msg = bus.recv(timeout)
        assert msg is not None, f"only {len(out)} of {n} frames arrived: {out}"
        out.append(msg)
    return out


def test_python_can_client_exchanges_frames_both_ways(serve, peer):
    server = serve(clock=lambda: 1234.5)
    with can.Bus(**server.bus_options()) as client:
        peer.send(frame(0x080))                                       # SYNC: no data
        peer.send(frame(0x181, bytes(range(8))))
        peer.send(frame(0x1ABCDEF0, b"\x01", extended=True))
        sync, tpdo, ext = received(client, 3)
        assert (sync.arbitration_id, bytes(sync.data), sync.is_extended_id) == (0x080, b"", False)
        assert bytes(tpdo.data) == bytes(range(8))
        assert ext.arbitration_id == 0x1ABCDEF0 and ext.is_extended_id
        client.send(frame(0x601, b"\x40\x41\x60\x00\x00\x00\x00\x00"))
        client.send(frame(0x000, b"\x01\x00"))
        client.send(frame(0x1FFFFFFF, b"", extended=True))
        sdo, nmt, last = received(peer, 3)
        assert (sdo.arbitration_id, bytes(sdo.data)) == (0x601, b"\x40\x41\x60\x00\x00\x00\x00\x00")
        assert (nmt.arbitration_id, bytes(nmt.data)) == (0x000, b"\x01\x00")
        assert last.is_extended_id and last.arbitration_id == 0x1FFFFFFF
        assert sdo.timestamp == 1234.5                                # stamped by the bridge's clock
    stats = server.statistics()
    assert stats.frames_to_clients == 3 and stats.frames_from_clients == 3 and stats.errors == 0


def test_frames_keep_their_own_time_where_representable_else_the_bridge_clock(serve, channel):
    server = serve(clock=lambda: 99.25)
    # as the emulated drives' bus does, this one keeps the sender's stamps
    with can.Bus(interface="virtual", channel=channel, preserve_timestamps=True) as drives_bus, \
            can.Bus(**server.bus_options()) as client:
        for k, t in enumerate((1797865942.123456, 0.000004, float("nan"), -1.0, 2.0 ** 40)):
            drives_bus.send(frame(0x700 + k, b"\x05", timestamp=t))
        seen = [m.timestamp for m in received(client, 5)]
    assert seen[0] == pytest.approx(1797865942.123456, abs=1e-6)
    assert seen[1] == pytest.approx(0.000004, abs=1e-9)
    assert seen[2:] == [99.25, 99.25, 99.25]                       # NaN, negative, beyond 2**32 s


def test_a_clients_frames_reach_the_other_clients_not_itself(serve, peer):
    server = serve()
    with can.Bus(**server.bus_options()) as a, can.Bus(**server.bus_options()) as b:
        a.send(frame(0x201, b"\x0f\x00"))
        assert received(peer, 1)[0].arbitration_id == 0x201
        assert received(b, 1)[0].arbitration_id == 0x201
        assert a.recv(0.2) is None


def test_remote_frames_both_ways(serve, peer, raw_clients):
    server = serve()
    client = raw_clients(server.address).open_raw("drives")
    client.send(b"< sendrtr 701 1 >")
    guard = received(peer, 1)[0]
    assert guard.is_remote_frame and guard.arbitration_id == 0x701 and guard.dlc == 1
    peer.send(can.Message(arbitration_id=0x705, is_remote_frame=True, dlc=0, is_extended_id=False))
    assert client.element().startswith(b"< rtr 705 ")


@pytest.mark.parametrize("element, answer", [
    (b"< send 123 >", b"length"),
    (b"< send 800 0 >", b"at most 7FF"),
    (b"< send 123 2 01 >", b"length 2 but 1 data bytes"),
    (b"< send 123 9 1 2 3 4 5 6 7 8 9 >", b"0 to 8 bytes"),
    (b"< send 12G 0 >", b"CAN ID"),
    (b"< send 123 1 100 >", b"data byte"),
    (b"< send 123456789 0 >", b"CAN ID"),
    (b"< send 3FFFFFFF 0 >", b"at most 1FFFFFFF"),
    (b"< bogus >", b"unknown command"),
    (b"< >", b"empty element"),
    (b"< add 1 0 123 1 ff >", b"not served"),
    (b"< fdsend 123 0 1 ff >", b"not served"),
    (b"< open drives >", b"open already"),
    (b"no brackets at all ", b"outside an element"),
    (b"< send \xff\xfe 0 >", b"printable ASCII"),
    (b"< send 123 < send 124 0 >", b"inside an element"),
])
def test_malformed_elements_get_an_error_and_the_session_goes_on(serve, peer, raw_clients, element, answer):
    server = serve()
    client = raw_clients(server.address).open_raw("drives")
    reply = client.ask(element)
    assert reply.startswith(b"< error ") and answer in reply, reply
    client.send(b"< send 123 2 aa 5 >")                            # the session still works
    msg = received(peer, 1)[0]
    assert (msg.arbitration_id, bytes(msg.data)) == (0x123, b"\xaa\x05")
    assert server.statistics().errors == 1


def test_before_open_only_the_served_bus_opens(serve, raw_clients):
    server = serve()
    first = raw_clients(server.address)
    assert first.element() == b"< hi >"
    assert first.ask(b"< send 123 0 >").startswith(b"< error unknown command")
    wrong = raw_clients(server.address)
    assert wrong.element() == b"< hi >"
    assert b"could not open bus 'vcan0'" in wrong.ask(b"< open vcan0 >")
    assert wrong.closed_by_server()                               # as socketcand: closed after
    assert first.ask(b"< open drives >") == b"< ok >"


def test_a_client_that_never_opens_the_bus_loses_its_place(serve, raw_clients):
    server = serve(Limits(open_within=0.2))
    idle, opened = raw_clients(server.address), raw_clients(server.address).open_raw("drives")
    assert idle.element() == b"< hi >"
    assert b"not opened within 0.2 s" in idle.element()
    assert idle.closed_by_server()
    assert opened.ask(b"< echo >") == b"< echo >"                 # an open session stays


def test_a_stream_of_garbage_never_stops_the_server(serve, peer, raw_clients):
    rng = random.Random(24)
    pieces = [b"< send 123 1 ff >", b"< echo >", b"<", b">", b"< send ", b"800 0 >", b"\x00\xff\x80",
              b"< open drives >", b"< rawmode >", b"< bcmmode >", b"x" * 300, b"<" + b"y" * 300 + b">", b" \n"]
    server = serve()
    client = raw_clients(server.address).open_raw("drives")
    stream = b"".join(rng.choice(pieces) for _ in range(3000)) + b"> < sendrtr 7FF 0 >"
    for start in range(0, len(stream), 977):
        client.send(stream[start:start + 977])
    ids = []
    while not ids or ids[-1] != 0x7FF:             # everything handled, in order, to the end
        msg = peer.recv(5.0)
        assert msg is not None, f"the session stopped after {len(ids)} frames"
        ids.append(msg.arbitration_id)
    assert set(ids) == {0x123, 0x7FF} and server.statistics().errors > 100
    other = raw_clients(server.address)
    assert other.element() == b"< hi >" and other.ask(b"< open drives >") == b"< ok >"
    assert other.ask(b"< echo >") == b"< echo >"


def test_over_long_elements_are_refused_once_and_skipped(serve, peer, raw_clients):
    server = serve()
    client = raw_clients(server.address).open_raw("drives")
    client.send(b"< send 123 0 " + b"0" * 100_000 + b" >< send 124 0 >")
    assert b"longer than 200" in client.element()
    assert received(peer, 1)[0].arbitration_id == 0x124
    client.send(b"<" + b" " * 1_000_000)                           # never closed: still one error
    assert b"longer than 200" in client.element()
    client.send(b"> < echo >")
    assert client.element() == b"< echo >"
    assert server.statistics().errors == 2


def test_connections_beyond_the_limit_are_refused_and_served_again_later(serve, raw_clients):
    server = serve(Limits(max_clients=3))
    clients = [can.Bus(**server.bus_options()) for _ in range(3)]
    try:
        extra = raw_clients(server.address)
        assert extra.element().startswith(b"< error too many clients (3)")
        assert extra.closed_by_server()
        clients.pop().shutdown()
        assert eventually(lambda: server.statistics().clients == 2)   # the server has seen it leave
        again = raw_clients(server.address)
        assert again.element() == b"< hi >"
        assert server.statistics().refused == 1
    finally:
        for c in clients:
            c.shutdown()


def test_a_client_that_never_reads_is_dropped_and_the_others_get_everything(serve, peer, raw_clients):
    server = serve(Limits(backlog_bytes=4096, send_buffer=32768))
    sleeper = raw_clients(server.address, receive_buffer=4096).open_raw("drives")
    with can.Bus(**server.bus_options()) as reader:
        peer.send(frame(0x700, b"\x05"))
        assert received(reader, 1)[0].arbitration_id == 0x700      # its handshake is over
        n = 5000                         # ~180 kB of elements: far beyond the sleeper's buffers
        got = 0
        for k in range(n):
            peer.send(frame(0x181, k.to_bytes(2, "little")))
            while (msg := reader.recv(0.0)) is not None:
                assert int.from_bytes(msg.data, "little") == got
                got += 1
        for msg in received(reader, n - got):
            assert int.from_bytes(msg.data, "little") == got
            got += 1
        assert sleeper.closed_by_server()
        stats = server.statistics()
        assert stats.dropped == 1 and stats.clients == 1


def test_a_client_over_its_rate_is_held_back_without_losing_frames(serve, peer, raw_clients):
    server = serve(Limits(frames_per_s=2000.0, burst=10))
    client = raw_clients(server.address).open_raw("drives")
    client.send(b"".join(f"< send 200 2 {k & 0xFF:x} {k >> 8:x} >".encode() for k in range(300)))
    values = [int.from_bytes(m.data, "little") for m in received(peer, 300)]
    assert values == list(range(300))


def test_the_token_bucket_allows_the_burst_then_the_rate():
    from controller.canbridge.session import Session
    session = Session(socket.socket(), None, "drives", Limits(frames_per_s=100.0, burst=10), lambda: 0.0,
                      lambda s: None)
    try:
        t0 = session.refilled
        assert sum(session.take_token(t0) for _ in range(20)) == 10
        assert session.token_due() == pytest.approx(t0 + 0.01)
        assert sum(session.take_token(t0 + 0.05) for _ in range(20)) == 5
        assert sum(session.take_token(t0 + 100.0) for _ in range(20)) == 10   # never above the burst
    finally:
        session.close()


def test_bcmmode_stops_forwarding_and_echo_answers(serve, peer, raw_clients):
    server = serve()
    client = raw_clients(server.address).open_raw("drives")
    assert client.ask(b"< bcmmode >") == b"< ok >"
    peer.send(frame(0x181, b"\x01"))
    assert eventually(lambda: server.statistics().bus_frames == 1)   # taken off the bus
    assert client.ask(b"< echo >") == b"< echo >"                   # the frame was not forwarded
    assert client.ask(b"< rawmode >") == b"< ok >"
    peer.send(frame(0x182, b"\x02"))
    assert client.element().startswith(b"< frame 182 ")


def test_ipv6_loopback_is_served_too(channel):
    with can.Bus(interface="virtual", channel=channel) as bus:
        try:
            server = SocketcandServer(bus, host="::1")
        except BusConfigError as exc:
            pytest.skip(f"no IPv6 loopback here: {exc}")
        with server, socket.create_connection(server.address, timeout=5.0) as client:
            assert server.url == f"can://[::1]:{server.port}"
            assert client.recv(64) == b"< hi >"


@pytest.mark.parametrize("host", ["0.0.0.0", "192.168.1.10", "::", "example.org"])
def test_only_loopback_unless_allowed(channel, host):
    with can.Bus(interface="virtual", channel=channel) as bus:
        with pytest.raises(BusConfigError, match="host"):
            SocketcandServer(bus, host=host)


@pytest.mark.parametrize("options, match", [
    ({"port": 70000}, "port"), ({"port": -1}, "port"), ({"channel": "a name"}, "bus name"),
    ({"channel": "x" * 17}, "bus name"), ({"limits": "many"}, "limits"),
])
def test_bad_settings_are_clear_errors(channel, options, match):
    with can.Bus(interface="virtual", channel=channel) as bus:
        with pytest.raises(BusConfigError, match=match):
            SocketcandServer(bus, **options)


@pytest.mark.parametrize("limits", [dict(max_clients=0), dict(frames_per_s=float("inf")), dict(burst=1.5),
                                    dict(max_element=8), dict(backlog_bytes=True), dict(open_within=0)])
def test_bad_limits_are_refused(limits):
    with pytest.raises(BusConfigError, match="bridge limit"):
        Limits(**limits)


def test_a_port_in_use_is_a_clear_error(serve, channel):
    server = serve()
    with can.Bus(interface="virtual", channel=channel) as bus:
        with pytest.raises(BusConfigError, match=f"port {server.port}.*choose another port"):
            SocketcandServer(bus, port=server.port)


def test_shutdown_is_idempotent_and_ends_every_session(serve, raw_clients):
    server = serve()
    address = server.address
    client = raw_clients(address).open_raw("drives")
    with server:
        pass
    server.shutdown()
    assert client.closed_by_server()
    with pytest.raises(OSError):
        socket.create_connection(address, timeout=1.0).close()


@pytest.mark.socketcan
@pytest.mark.skipif(not os.path.exists("/sys/class/net/vcan0"), reason="no vcan0 SocketCAN interface")
def test_a_socketcan_bus_is_served_as_socketcand_would():
    with can.Bus(interface="socketcan", channel="vcan0") as other, \
            SocketcandServer(can.Bus(interface="socketcan", channel="vcan0"), channel="vcan0", own_bus=True) as server, \
            can.Bus(**server.bus_options()) as client:
        other.send(frame(0x123, b"\x01"))
        assert bytes(received(client, 1)[0].data) == b"\x01"
        client.send(frame(0x124, b"\x02"))
        assert received(other, 1)[0].arbitration_id == 0x124
