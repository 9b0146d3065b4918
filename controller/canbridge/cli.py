"""The options that let a command serve its bus to other processes: ``--socketcand PORT``.

``controller drives --socketcand 29536`` serves the drives' bus on 127.0.0.1 port 29536 and prints
one line saying where and how to connect (:func:`served_line`); a master in another process
then uses python-can's ``socketcand`` interface with the same channel name.
"""

from __future__ import annotations

import argparse
import contextlib
import sys

from controller.canbridge.beacon import Beacon
from controller.canbridge.protocol import check_bus_name
from controller.canbridge.limits import check_host
from controller.canbridge.server import SocketcandServer
from controller.cli_support import UsageError
from controller.errors import BusConfigError

LOOPBACK = "127.0.0.1"
#: While serving, the interpreter hands the GIL over at least this often [s] (Python's default is
#: 5 ms): a frame waits for the bridge's threads to get it, and the drives' own cycle thread
#: holds it in between (as the runtime's kernel process does, 0.5 ms).
SWITCH_INTERVAL = 0.0005


def add_arguments(cmd: argparse.ArgumentParser) -> None:
    """Add ``--socketcand PORT``, ``--host`` and ``--allow-remote`` to a command's parser."""
    group = cmd.add_argument_group("serving the bus to masters in other processes")
    group.add_argument("--socketcand", metavar="PORT", type=int,
                       help="serve the bus over TCP in socketcand's protocol on PORT (0: a free one, "
                            "printed); a master connects with python-can's interface 'socketcand'")
    group.add_argument("--host", default=LOOPBACK,
                       help="address to serve on (default 127.0.0.1; another one needs --allow-remote)")
    group.add_argument("--allow-remote", action="store_true",
                       help="allow a --host other than loopback: whoever reaches it can move the axes")
    group.add_argument("--beacon", action="store_true",
                       help="announce the bus as socketcand does (UDP to 127.0.0.1 port 42000 every 2 s), "
                            "for can.detect_available_configs(interfaces=['socketcand'])")


def served_line(server: SocketcandServer) -> str:
    """What the command prints once it serves: where, and python-can's client for it."""
    host, port = server.address
    return (f"socketcand: bus {server.channel!r} served on {host} port {port}; connect with "
            f"can.Bus(interface=\"socketcand\", host=\"{host}\", port={port}, channel=\"{server.channel}\")")


def check_arguments(args: argparse.Namespace, channel) -> tuple[int | None, str, bool]:
    """(port or None, host, allow_remote) of the options, checked before anything starts."""
    port = getattr(args, "socketcand", None)     # (a Namespace built by hand may lack them all)
    host, allow_remote = getattr(args, "host", LOOPBACK), getattr(args, "allow_remote", False)
    if port is None:
        if host != LOOPBACK or allow_remote or getattr(args, "beacon", False):
            raise UsageError("--host, --allow-remote and --beacon go with --socketcand PORT")
        return None, host, allow_remote
    check_host(host, allow_remote)
    if not 0 <= port <= 65535:
        raise BusConfigError(f"--socketcand {port}: a TCP port 0..65535 (0: any free one)")
    check_bus_name(str(channel))
    return port, host, allow_remote


@contextlib.contextmanager
def serving(args: argparse.Namespace, interface: str, channel, show=None):
    """Serve ``interface``/``channel`` as the options ask while the block runs (None if they
    do not ask): the server opens a bus of its own on the channel and prints :func:`served_line`."""
    port, host, allow_remote = check_arguments(args, channel)
    if port is None:
        yield None
        return
    from controller.fieldbus.network import open_bus
    name = str(channel)
    bus = open_bus(interface, channel)
    try:
        server = SocketcandServer(bus, name, host, port, allow_remote=allow_remote, own_bus=True)
    except BaseException:
        bus.shutdown()
        raise
    switching = sys.getswitchinterval()
    sys.setswitchinterval(min(switching, SWITCH_INTERVAL))
    with server, (Beacon(server) if getattr(args, "beacon", False) else contextlib.nullcontext()):
        if show is None:
            print(served_line(server), flush=True)
        else:
            show(served_line(server))
        try:
            yield server
        finally:
            sys.setswitchinterval(switching)
