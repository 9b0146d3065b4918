"""Alarms: what went wrong, where and when; the active list the pendant shows and a log file.

An alarm has an ``id`` (increasing), a ``code`` (the CiA 301/402 emergency error code for drive
faults, ``0xFFxx`` for the cabinet's own monitors), a text, the controller time, the 1-based
axis when one is to blame, and a severity: ``fault`` alarms stop the robot and need ``reset``,
``warning`` and ``info`` alarms are only reported. Raising an alarm that is already active (same
code and axis) does not add a second one.

The kernel owns the list and alone raises into it: the parts that find an alarm (the safety
monitor, the motion supervisor) return an :class:`AlarmNote` saying what to raise, and the kernel
raises it (:meth:`AlarmList.raise_note`).

The log file gets one line per raise, acknowledgement and clear, appended and flushed at once,
so that it survives a crash of the cabinet process::

    12.345 RAISE id=3 code=0x8611 axis=2 severity=fault following error too large
"""

from __future__ import annotations

import threading
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Callable

# Drive faults (CiA 301 / CiA 402 emergency error codes, as the drives send them in EMCY).
FOLLOWING_ERROR = 0x8611
HEARTBEAT = 0x8130
ENCODER = 0x7305
OVERCURRENT = 0x2310
# The cabinet's own monitors.
LATE_CYCLE = 0xFF01
ESTOP = 0xFF02
ENABLING_RELEASED = 0xFF03
JOG_SINGULARITY = 0xFF04
JOG_JOINT_LIMIT = 0xFF05
T1_SPEED = 0xFF06
CONTROL_LOST = 0xFF07
PROGRAM_ERROR = 0xFF08
DRIVE_FAULT = 0xFF09
JOINT_LIMIT = 0xFF0A
COLLISION = 0xFF0B
STORED_PARAMETERS = 0xFF0C      # (a warning at start: see runtime/service/stored_parameters.py)

SEVERITIES = ("fault", "warning", "info")


@dataclass(frozen=True)
class Alarm:
    """One alarm; :meth:`as_dict` gives the API's fields (``code`` as ``"0x8611"``)."""

    id: int
    code: int
    text: str
    time: float
    axis: int | None = None
    severity: str = "fault"
    active: bool = True
    acknowledged: bool = False

    def as_dict(self) -> dict:
        d = asdict(self)
        d["code"] = f"0x{self.code:04X}"
        return d


@dataclass(frozen=True)
class AlarmNote:
    """An alarm to raise (the arguments of :meth:`AlarmList.raise_alarm`): what a part of the
    kernel found, handed to the list's owner, who raises it."""

    code: int
    text: str
    time: float
    axis: int | None = None
    severity: str = "fault"


class AlarmList:
    """The cabinet's alarms: active ones and recent history, thread-safe, optionally logged.

    Parameters
    ----------
    log_path : file to append alarm lines to (its folder is created), or None for none.
    on_alarm : called with each newly raised :class:`Alarm` (outside the lock).
    keep : how many inactive, acknowledged alarms to keep for the snapshot.
    """

    def __init__(self, log_path: str | Path | None = None,
                 on_alarm: Callable[[Alarm], None] | None = None, keep: int = 50):
        self._alarms: list[Alarm] = []
        self._next_id = 1
        self._lock = threading.Lock()
        self._on_alarm = on_alarm
        self._keep = keep
        self._log = None
        self.log_path = Path(log_path) if log_path is not None else None
        if self.log_path is not None:
            self.log_path.parent.mkdir(parents=True, exist_ok=True)
            self._log = open(self.log_path, "a", encoding="utf-8")

    def raise_alarm(self, code: int, text: str, time: float, axis: int | None = None,
                    severity: str = "fault") -> Alarm | None:
        """Add an alarm unless one with the same code and axis is active; returns the new one."""
        if severity not in SEVERITIES:
            raise ValueError(f"alarm severity must be one of {SEVERITIES}, got {severity!r}")
        with self._lock:
            for a in self._alarms:
                if a.active and a.code == code and a.axis == axis:
                    return None
            alarm = Alarm(self._next_id, int(code), text, float(time), axis, severity)
            self._next_id += 1
            self._alarms.append(alarm)
            self._write(time, "RAISE", alarm)
            self._trim()
        if self._on_alarm is not None:
            self._on_alarm(alarm)
        return alarm

    def raise_note(self, note: AlarmNote) -> Alarm | None:
        """:meth:`raise_alarm` with what ``note`` says."""
        return self.raise_alarm(note.code, note.text, note.time, note.axis, note.severity)

    def acknowledge(self, alarm_id: int, time: float) -> Alarm:
        """Acknowledge one alarm; an inactive acknowledged alarm leaves the list later."""
        with self._lock:
            for i, a in enumerate(self._alarms):
                if a.id == alarm_id:
                    self._alarms[i] = a = replace(a, acknowledged=True)
                    self._write(time, "ACK", a)
                    self._trim()
                    return a
        raise KeyError(alarm_id)

    def reset(self, time: float) -> list[Alarm]:
        """What ``reset`` does: acknowledge every alarm and clear them (conditions were rechecked)."""
        with self._lock:
            cleared = []
            for i, a in enumerate(self._alarms):
                if a.active or not a.acknowledged:
                    self._alarms[i] = a = replace(a, active=False, acknowledged=True)
                    self._write(time, "CLEAR", a)
                    cleared.append(a)
            self._trim()
            return cleared

    def active(self, severity: str | None = None) -> list[Alarm]:
        with self._lock:
            return [a for a in self._alarms if a.active and (severity is None or a.severity == severity)]

    def snapshot(self) -> list[dict]:
        with self._lock:
            return [a.as_dict() for a in self._alarms]

    def all(self) -> list[Alarm]:
        with self._lock:
            return list(self._alarms)

    def _trim(self) -> None:
        done = [a for a in self._alarms if not a.active and a.acknowledged]
        if len(done) > self._keep:
            drop = {a.id for a in done[: len(done) - self._keep]}
            self._alarms = [a for a in self._alarms if a.id not in drop]

    def _write(self, time: float, what: str, a: Alarm) -> None:
        if self._log is None:
            return
        axis = "-" if a.axis is None else str(a.axis)
        self._log.write(f"{time:.3f} {what} id={a.id} code=0x{a.code:04X} axis={axis} "
                        f"severity={a.severity} {a.text}\n")
        self._log.flush()

    def close(self) -> None:
        """Close the log file (idempotent)."""
        with self._lock:
            if self._log is not None:
                self._log.close()
                self._log = None
