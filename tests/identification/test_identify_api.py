"""Load identification through the cabinet's API and ``controller identify-load``: the emulated
arm carries a payload the controller is not told; the routine finds it and offers it as LOAD."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

from controller.cli import main
from controller.robot.dynamics import Payload
from controller.runtime import VirtualController


def test_identify_load_through_the_api_finds_the_payload_and_applies_it(tmp_path):
    payload = Payload.of(3.0, (0.03, -0.02, 0.09))
    c = VirtualController(clock="lockstep", programs_dir=tmp_path, channel=f"id-api-{os.getpid()}",
                          drive_options={"payload": payload})
    try:
        s = c.connect()
        for name, args in (("take_control", {}), ("servo_on", {}), ("set_mode", {"mode": "T2"}),
                           ("enabling", {"state": "enabled"})):
            assert s.command(name, **args).ok, name
        early = s.command("load_identification")
        assert not early.ok and "no identification has run" in str(early.error)
        plan = s.command("identify_load")
        assert plan.ok, plan.error
        assert plan.data["axes"] == [3, 5, 6]
        busy = s.command("load_identification")
        assert not busy.ok and "still moving" in str(busy.error)
        while c.kernel_state() == "jogging":           # the operator holds the enabling switch
            s.command("enabling", state="enabled")
            end = c.time + 0.1
            c.run_until(lambda: c.time >= end - 1e-9, 1.0)
        assert not [a for a in s.command("get_state").data["alarms"] if a["code"] == "0xFF0B"]
        result = s.command("load_identification", apply=True)
        assert result.ok, result.error
        d = result.data
        assert abs(d["mass"] - 3.0) <= 0.06 and d["mass_std"] > 0
        assert np.linalg.norm(np.array(d["cog_mm"]) - [30.0, -20.0, 90.0]) <= 2.0
        assert d["applied"] and d["load"].startswith("LOAD(3")
        state = s.command("get_state").data
        assert state["payload"]["mass"] == pytest.approx(d["mass"], abs=1e-3)   # the active load now
    finally:
        c.shutdown()


def test_identify_load_is_refused_in_t1_and_on_the_inertia_plant(tmp_path):
    for plant, mode, text in (("dynamics", "T1", "switch to T2"), ("inertia", "T2", "--plant dynamics")):
        c = VirtualController(clock="lockstep", programs_dir=tmp_path, plant=plant,
                              channel=f"id-refuse-{plant}-{os.getpid()}")
        try:
            s = c.connect()
            for name, args in (("take_control", {}), ("servo_on", {}), ("set_mode", {"mode": mode}),
                               ("enabling", {"state": "enabled"})):
                assert s.command(name, **args).ok, name
            reply = s.command("identify_load")
            assert not reply.ok and text in str(reply.error), reply.error
            assert c.kernel_state() == "idle"                 # nothing moved
        finally:
            c.shutdown()


def test_the_cli_prints_the_fit_and_the_load_line(capsys):
    assert main(["identify-load", "--payload", "1.2,0,0,40"]) == 0
    out = capsys.readouterr().out
    mass = float(re.search(r"mass\s+(\S+) \+- (\S+) kg", out).group(1))
    assert abs(mass - 1.2) <= 0.024
    z = float(re.search(r"z (-?\d+\.\d) \+-", out).group(1))
    assert abs(z - 40.0) <= 2.0
    assert re.search(r"use\s+LOAD\(1\.[12]\d*, -?0(\.\d)?, -?0(\.\d)?, (39|40|41)(\.\d)?\)", out), out
    assert main(["identify-load", "--payload", "1.2,0,0"]) == 2
    assert "four numbers" in capsys.readouterr().err
