"""Fixtures of the bridge tests: a virtual bus served over loopback, raw protocol clients."""

from __future__ import annotations

import itertools
import re
import socket
import threading
import time

import can
import pytest

from controller.canbridge import Limits, SocketcandServer

_numbers = itertools.count()
ELEMENT = re.compile(rb"<[^>]*>")


class RawClient:
    """A socketcand client written by hand: what a C or PLC master would send and read."""

    def __init__(self, address, receive_buffer: int | None = None):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if receive_buffer:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer)
        self.sock.settimeout(5.0)
        self.sock.connect(address)
        self.buffer = b""

    def send(self, data: bytes) -> None:
        self.sock.sendall(data)

    def element(self, timeout: float = 5.0) -> bytes | None:
        """The next element the server sends; None if the connection ends first."""
        end = time.monotonic() + timeout
        while not (m := ELEMENT.search(self.buffer)):
            self.sock.settimeout(max(0.01, end - time.monotonic()))
            try:
                chunk = self.sock.recv(4096)
            except (ConnectionResetError, socket.timeout):
                return None
            if not chunk:
                return None
            self.buffer += chunk
        self.buffer = self.buffer[m.end():]
        return m.group(0)

    def ask(self, data: bytes) -> bytes | None:
        self.send(data)
        return self.element()

    def open_raw(self, channel: str) -> "RawClient":
        assert self.element() == b"< hi >"
        assert self.ask(f"< open {channel} >".encode()) == b"< ok >"
        assert self.ask(b"< rawmode >") == b"< ok >"
        return self

    def closed_by_server(self, timeout: float = 5.0) -> bool:
        """True once the server has closed the connection (what it sent before is skipped)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.sock.settimeout(0.2)
            try:
                if not self.sock.recv(65536):
                    return True
            except socket.timeout:
                continue
            except ConnectionResetError:
                return True
        return False

    def close(self) -> None:
        self.sock.close()


@pytest.fixture
def channel():
    """A virtual channel of this test alone, short enough to be a socketcand bus name."""
    return f"bridge-{next(_numbers)}"


@pytest.fixture
def peer(channel):
    """A bus on the served channel: the drives' side of the bridge (it keeps the sender's
    timestamps, as the emulated drives' bus does)."""
    with can.Bus(interface="virtual", channel=channel, preserve_timestamps=True) as bus:
        yield bus


@pytest.fixture
def serve(channel):
    """``serve(**options)`` -> a SocketcandServer of the channel on 127.0.0.1, shut down after."""
    servers = []

    def start(limits: Limits | None = None, **options):
        bus = can.Bus(interface="virtual", channel=channel, preserve_timestamps=True)
        server = SocketcandServer(bus, channel="drives",
                                  limits=limits, own_bus=True, **options)
        servers.append(server)
        return server

    yield start
    for server in servers:
        server.shutdown()


@pytest.fixture
def raw_clients():
    """``connect(address, **options)`` -> a RawClient, closed after the test."""
    clients = []

    def connect(address, **options):
        client = RawClient(address, **options)
        clients.append(client)
        return client

    yield connect
    for client in clients:
        client.close()


def _bridge_threads() -> set[threading.Thread]:
    return {t for t in threading.enumerate() if t.name.startswith("canbridge-")}


@pytest.fixture(autouse=True)
def no_bridge_threads_left():
    """A test leaves no bridge thread behind (a module's drives process keeps its own)."""
    before = _bridge_threads()
    yield
    end = time.monotonic() + 2.0
    while time.monotonic() < end and _bridge_threads() - before:
        time.sleep(0.01)
    left = [t.name for t in _bridge_threads() - before]
    assert not left, f"bridge threads left behind: {left}"
