"""The ``--socketcand PORT`` options as a command uses them (``controller drives``)."""

from __future__ import annotations

import argparse
import re

import can
import pytest

from controller.canbridge.cli import add_arguments, serving
from controller.cli_support import UsageError
from controller.errors import BusConfigError


def options(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    return parser.parse_args(argv)


def test_the_printed_line_is_all_a_master_needs(peer, channel):
    lines = []
    with serving(options("--socketcand", "0"), "virtual", channel, show=lines.append) as server:
        assert server is not None and len(lines) == 1
        m = re.search(r'can\.Bus\(interface="socketcand", host="([^"]+)", port=(\d+), channel="([^"]+)"\)',
                      lines[0])
        with can.Bus(interface="socketcand", host=m.group(1), port=int(m.group(2)), channel=m.group(3)) as bus:
            peer.send(can.Message(arbitration_id=0x701, data=b"\x05", is_extended_id=False))
            msg = bus.recv(5.0)
            assert msg is not None and (msg.arbitration_id, bytes(msg.data)) == (0x701, b"\x05")
    assert m.group(1) == "127.0.0.1"


def test_without_the_option_nothing_is_served(channel):
    with serving(options(), "virtual", channel) as server:
        assert server is None


@pytest.mark.parametrize("argv, error, match", [
    (("--host", "127.0.0.2"), UsageError, "go with --socketcand"),
    (("--beacon",), UsageError, "go with --socketcand"),
    (("--allow-remote",), UsageError, "go with --socketcand"),
    (("--socketcand", "0", "--host", "0.0.0.0"), BusConfigError, "allow it explicitly"),
    (("--socketcand", "99999"), BusConfigError, "--socketcand 99999: a TCP port"),
])
def test_options_that_cannot_work_are_refused(channel, argv, error, match):
    with pytest.raises(error, match=match):
        with serving(options(*argv), "virtual", channel):
            pass


def test_a_channel_socketcand_cannot_name_is_refused():
    with pytest.raises(BusConfigError, match="bus name"):
        with serving(options("--socketcand", "0"), "virtual", "a-channel-name-too-long"):
            pass


def test_the_drives_command_refuses_such_options_before_the_drives_start(capsys):
    from controller.cli import main
    assert main(["drives", "--socketcand", "0", "--host", "10.1.2.3"]) == 1
    out, err = capsys.readouterr()
    assert "allow it explicitly" in err and "emulated CiA 402 drives" not in out
