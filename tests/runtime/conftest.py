"""Fixtures: a lockstep cabinet (six emulated drives on a virtual bus of its own) and programs."""

from __future__ import annotations

import itertools
import os

import pytest

from controller.runtime.controller import VirtualController
from runtime_helpers import Operator

MOVES = """\
PROGRAM moves
  MOVJ HOME VJ=50% FINE
  MOVL A V=300mm/s FINE
  MOVL B V=300mm/s FINE
  SET DO[2]=ON
  WAIT 0.2s
  MOVJ HOME VJ=50% FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  A = CART(385, 150, 654.378, -150, 0, -90)
  B = CART(385, -150, 554.378, -150, 0, -90)
"""

FAST = """\
PROGRAM fast
  MOVJ HOME VJ=50% FINE
  MOVL A V=1000mm/s FINE
  MOVL B V=1000mm/s FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  A = CART(385, 150, 654.378, -150, 0, -90)
  B = CART(385, -150, 554.378, -150, 0, -90)
"""

WAITS = """\
PROGRAM waits
  MOVJ HOME VJ=50% FINE
  WAIT DI[3]=ON TIMEOUT=5s
  IF TIMEDOUT THEN
    SET DO[5]=ON
  ELSE
    SET DO[4]=ON
  ENDIF
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
"""

_channels = itertools.count()


@pytest.fixture
def programs(tmp_path):
    folder = tmp_path / "programs"
    folder.mkdir()
    for name, text in (("moves", MOVES), ("fast", FAST), ("waits", WAITS)):
        (folder / f"{name}.prg").write_text(text)
    return folder


@pytest.fixture
def cabinet(programs, tmp_path):
    c = VirtualController(clock="lockstep", programs_dir=programs, alarm_log=tmp_path / "alarms.log",
                          channel=f"rt-test-{os.getpid()}-{next(_channels)}")
    yield c
    c.shutdown()


@pytest.fixture
def op(cabinet):
    return Operator(cabinet)
