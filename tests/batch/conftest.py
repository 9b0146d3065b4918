"""Fixtures of the batch tests: one local Dask cluster of two worker processes (on loopback) for
the whole session, and a folder of short programs (a good one, one with an error, one waiting)."""

from __future__ import annotations

import pytest

from controller.batch.execution import dask_client

GOOD = """PROGRAM good
  MOVJ HOME VJ=60% FINE
  MOVJ P1 VJ=60% FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  P1 = JOINT(20, 10, 0, 0, 30, 0)
"""
# line 3, column 8: the point NOWHERE is not in the table
BAD = """PROGRAM bad
  MOVJ HOME VJ=60% FINE
  MOVL NOWHERE V=100mm/s FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
"""
# waits for an input nothing sets: ends at the run's controller-time --timeout
WAITS = """PROGRAM waits
  MOVJ HOME VJ=60% FINE
  WAIT DI[9]=ON
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
"""


@pytest.fixture(scope="session")
def client():
    with dask_client(workers=2) as c:
        c.wait_for_workers(2, timeout=120)
        yield c


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    programs = tmp_path_factory.mktemp("batch") / "cell"
    programs.mkdir()
    for name, text in (("good", GOOD), ("bad", BAD), ("waits", WAITS)):
        (programs / f"{name}.prg").write_text(text)
    return programs
