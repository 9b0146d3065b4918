"""socketcand's elements: cut from a stream however it is split, formatted as python-can's
client parses them."""

from __future__ import annotations

import can
import pytest
from can.interfaces.socketcand.socketcand import convert_ascii_message_to_can_message

from controller.canbridge import protocol
from controller.errors import BridgeError

STREAM = b"< open drives >< rawmode >\n  < send 601 8 40 41 60 0 0 0 0 0 >< echo >"


def test_a_stream_cut_anywhere_gives_the_same_elements():
    whole = protocol.ElementReader().feed(STREAM)
    assert whole == [b"< open drives >", b"< rawmode >", b"< send 601 8 40 41 60 0 0 0 0 0 >", b"< echo >"]
    reader = protocol.ElementReader()
    bytewise = [e for k in range(len(STREAM)) for e in reader.feed(STREAM[k:k + 1])]
    assert bytewise == whole


def test_buffered_data_stays_within_the_limit():
    reader = protocol.ElementReader(limit=50)
    out = reader.feed(b"< send " + b"1" * 49)
    assert [str(e) for e in out] == ["element longer than 50 characters, ignored"]
    assert reader.feed(b"2" * 10_000) == []
    assert reader.feed(b" >< echo >") == [b"< echo >"]


@pytest.mark.parametrize("msg", [
    can.Message(arbitration_id=0x080, data=b"", is_extended_id=False),
    can.Message(arbitration_id=0x181, data=bytes(range(250, 256)) + b"\x00\x0f", is_extended_id=False),
    can.Message(arbitration_id=0x00000123, data=b"\x01", is_extended_id=True),
])
def test_python_cans_client_reads_our_frames_back(msg):
    element = protocol.format_frame(msg, 1797865942.000001)
    back = convert_ascii_message_to_can_message(element.decode())
    assert back.arbitration_id == msg.arbitration_id and back.is_extended_id == msg.is_extended_id
    assert bytes(back.data) == bytes(msg.data) and back.timestamp == pytest.approx(1797865942.000001, abs=1e-6)


def test_frames_classic_can_cannot_carry_are_not_formatted():
    fd = can.Message(arbitration_id=0x181, data=bytes(12), is_fd=True, is_extended_id=False)
    assert protocol.format_frame(fd, 1.0) is None


def test_the_microseconds_carry_into_the_seconds():
    msg = can.Message(arbitration_id=0x080, data=b"", is_extended_id=False)
    assert protocol.format_frame(msg, 41.9999996) == b"< frame 080 42.000000  >"


def test_error_texts_fit_an_element_and_keep_clear_of_brackets():
    element = protocol.error_element("<" + "x" * 500 + ">\n")
    assert len(element) <= protocol.MAX_ELEMENT and element.count(b"<") == 1 and element.count(b">") == 1


def test_a_bus_of_the_wrong_kind_of_name_is_refused():
    from controller.errors import BusConfigError
    with pytest.raises(BusConfigError, match="1 to 16"):
        protocol.check_bus_name("emulated-drives-17-test")
    with pytest.raises(BridgeError, match="standard ID"):
        protocol.parse_send(["800", "0"], 0.0)


def test_the_beacon_names_the_served_bus_and_its_url(serve):
    import socket
    import xml.etree.ElementTree as ET

    from controller.canbridge import Beacon
    server = serve()
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as listener:
        listener.bind(("127.0.0.1", 0))
        listener.settimeout(5.0)
        with Beacon(server, target=listener.getsockname(), interval=0.1, name="cell<&>"):
            beacons = [ET.fromstring(listener.recv(1024).decode()) for _ in range(2)]   # it repeats
    for root in beacons:            # what python-can's detect_beacon reads
        assert root.tag == "CANBeacon" and root.attrib["name"] == "cell<&>"
        assert root.find("URL").text == f"can://127.0.0.1:{server.port}"
        assert [bus.attrib["name"] for bus in root.iter("Bus")] == ["drives"]


def test_a_beacon_interval_beyond_socketcands_is_refused(serve):
    from controller.canbridge import Beacon
    from controller.errors import BusConfigError
    with pytest.raises(BusConfigError, match="at least every 3 s"):
        Beacon(serve(), interval=10.0)
