"""The planning process's side of :mod:`controller.runtime.service.planning`: its planner, loaded
once by :func:`load_planner` (from :func:`~controller.runtime.service.planner_boot.boot`), and
the two calls the cabinet sends it (:func:`ping`, :func:`plan`).

A module of its own so that the light boot step and the cabinet's side both import it and
neither imports the other."""

from __future__ import annotations

import time

from controller.errors import PlanningError
from controller.planner import Planner
from controller.robot import load_robot

_planner: Planner | None = None
_booted: tuple[float, float] = (0.0, 0.0)   # wall-clock times the planning process began and was ready


def load_planner(robot_source: str, period: float, began: float) -> None:
    """(The planning process, from :func:`~controller.runtime.service.planner_boot.boot`,
    which began at the wall-clock time ``began``) the robot and its planner."""
    global _planner, _booted
    _planner = Planner(load_robot(robot_source), period=period)
    _booted = (began, time.time())


def ping() -> tuple[float, float] | None:
    """When the planning process began and was ready (wall clock), or None without a planner."""
    return _booted if _planner is not None else None


def plan(requests, q_start, t1: bool):
    try:
        return ("ok", _planner.plan(requests, q_start, override=1.0, t1=t1))
    except PlanningError as exc:       # PlanningError does not survive pickling: send its text
        return ("error", str(exc), exc.reason)
    except Exception as exc:           # noqa: BLE001 - any other failure, said as it is
        return ("error", f"the planner failed: {exc!r}", "invalid")
