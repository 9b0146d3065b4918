"""``pendant --connect HOST:PORT --token-file FILE``: the pendant passes a served cabinet's token."""

from __future__ import annotations

import os

from controller.runtime import VirtualController
from controller.runtime.service.server import ControllerServer
from controller.runtime.wire.tokens import load_or_create_token
from pendant.processes import attach


def test_the_pendant_connection_passes_the_token(tmp_path):
    token, _ = load_or_create_token(tmp_path / "token")
    with VirtualController(clock="lockstep", programs_dir=tmp_path, channel=f"pendant-token-{os.getpid()}") as cabinet:
        with ControllerServer(cabinet, "127.0.0.1", 0, token=token) as server:
            with_token = attach(server.host, server.port, token=token)
            try:
                assert with_token.command("get_state").ok
            finally:
                with_token.close()
            without = attach(server.host, server.port)
            try:
                reply = without.command("get_state")
                assert not reply.ok and "token" in reply.error
            finally:
                without.close()
