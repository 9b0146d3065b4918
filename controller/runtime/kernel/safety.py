"""The safety monitor: what stops the robot, and the alarms that say why.

Each cycle it checks the setpoint (joint limits, the T1 speed monitor) before it is sent and
the drives' answer after (EMCY alarms, drive faults, heartbeats), applies the enabling switch's
watchdog, and counts late cycles. A late cycle is a warning in the log and the statistics; it
becomes an alarm only when :data:`LATE_WINDOW` consecutive periods are missed, well below the
drives' SYNC timeout (then the drives would notice). What must happen it returns as a
:class:`Verdict`: the alarms to raise, and for a fault a quick stop on every drive and the
program interrupted, which the kernel carries out: the monitor writes no alarm, no setpoint and
no state.
"""

from __future__ import annotations

import queue
from dataclasses import dataclass

import numpy as np

from controller.runtime.kernel import alarm_list as codes
from controller.runtime.kernel.alarm_list import AlarmNote
from controller.runtime.kernel.operating_modes import T1_TCP_SPEED, ModeRules
from controller.runtime.kernel.states import State

#: The T1 monitor trips above this commanded TCP speed [m/s] (cap plus sampling noise).
T1_MONITOR = T1_TCP_SPEED * 1.03 + 1e-3
#: A setpoint may move a joint at most this multiple of its velocity limit in one period.
STEP_MARGIN = 1.10
#: The states in which the setpoint moves (the step limit and the T1 monitor apply).
_MOVING = frozenset((State.RUNNING, State.HELD, State.JOGGING))
#: Consecutive missed periods that raise the late-cycle alarm (the realtime drives fault after 25).
LATE_WINDOW = 10
#: At most one late-cycle warning line per this many seconds of controller time.
LATE_LOG_INTERVAL = 1.0


@dataclass(frozen=True)
class Verdict:
    """What the safety monitor found must happen: the ``alarms`` raised (in order), then a fault
    stop saying ``text`` (None: no stop, the alarms only); ``setpoint`` (6,) [rad], when set,
    goes out instead of the one checked; ``collision``: the stop is collision supervision's."""

    text: str | None
    setpoint: np.ndarray | None = None
    alarms: tuple[AlarmNote, ...] = ()
    collision: bool = False           # collision supervision's (a retract may follow the stop)


#: The states in which a fault changes nothing more (already stopped, or not yet up).
_STOPPED = (State.FAULT, State.ESTOP, State.BOOTING)


class SafetyMonitor:
    """Supervision of one kernel (see the module docstring); it reads the kernel's state.

    Parameters
    ----------
    kernel : the MotionKernel it supervises (read only: state, mode, setpoints, the master's
        alarm queue and clock); the alarms it finds go back to it in each :class:`Verdict`.
    """

    def __init__(self, kernel):
        self.kernel = kernel
        self.late_cycles = 0
        self.consecutive_late = 0
        self._late_logged_at = float("-inf")
        self._late_unlogged = 0
        self._overruns_seen = 0
        lim, period = kernel.robot.limits, kernel.period
        #: The bounds of an ordinary setpoint, checked in one pass (the precise checks below
        #: run only for a setpoint outside them)
        self._bounds = tuple(zip((lim.lower - 1e-6).tolist(), (lim.upper + 1e-6).tolist(),
                                 (lim.velocity * period * STEP_MARGIN + 1e-9).tolist()))
        #: Motor to joint torque (0x6077 is the motor's)
        self._gear = np.array([j.gear_ratio for j in kernel.robot.joints])

    def _fault(self, code: int | None, text: str, axis: int | None = None,
               setpoint: np.ndarray | None = None) -> Verdict | None:
        """The alarm to raise; a fault verdict unless the cabinet is stopped already (then the
        alarm alone)."""
        k = self.kernel
        alarms = () if code is None else (AlarmNote(code, text, k.time, axis),)
        if setpoint is None and k.machine.state in _STOPPED:
            return Verdict(None, alarms=alarms) if alarms else None
        return Verdict(text, setpoint, alarms, collision=code == codes.COLLISION)

    # --- before the setpoint goes out ----------------------------------------------------------

    def check_setpoint(self, q: np.ndarray, q_prev: np.ndarray) -> Verdict | None:
        """None when setpoint ``q`` (6,) [rad] may go out (from ``q_prev``); else the verdict:
        a fault, with the setpoint to send instead (held, or clipped to the limits)."""
        k = self.kernel
        moving = k.machine.state in _MOVING
        reduced = moving and ModeRules.of(k.mode).reduced_speed
        # six joints: plain floats compare faster than numpy calls on six-element arrays
        if not reduced and all(lower <= x <= upper and -step <= x - p <= step for x, p, (lower, upper, step)
                               in zip(q.tolist(), q_prev.tolist(), self._bounds)):
            return None    # finite (NaN fails every comparison), in its limits, no jump
        lim = k.robot.limits
        if not np.all(np.isfinite(q)):
            return self._fault(codes.JOINT_LIMIT, "setpoint not finite: motion stopped (this is a bug)",
                               setpoint=q_prev.copy())
        step = np.abs(q - q_prev)
        too_fast = step > lim.velocity * k.period * STEP_MARGIN + 1e-9
        if np.any(too_fast) and moving:
            bad = int(np.argmax(too_fast))
            return self._fault(codes.JOINT_LIMIT, f"setpoint step of {k.robot.joint_names[bad]} beyond its velocity "
                               f"limit ({np.degrees(step[bad]) / k.period:.0f} deg/s): motion stopped", axis=bad + 1,
                               setpoint=q_prev.copy())
        if not lim.within(q, tol=1e-6):
            bad = int(np.argmax((q < lim.lower - 1e-6) | (q > lim.upper + 1e-6)))
            return self._fault(codes.JOINT_LIMIT, f"setpoint beyond the limit of {k.robot.joint_names[bad]}: "
                               "motion stopped", axis=bad + 1, setpoint=np.clip(q, lim.lower, lim.upper))
        if reduced:
            p = k.robot.fk(np.stack([q_prev, q]))[:, :3, 3]
            v = float(np.linalg.norm(p[1] - p[0])) / k.period
            if v > T1_MONITOR:
                return self._fault(codes.T1_SPEED, f"T1 speed monitor: TCP at {v * 1e3:.0f} mm/s, above "
                                   f"{T1_TCP_SPEED * 1e3:.0f} mm/s")
        return None

    # --- after the drives answered -------------------------------------------------------------

    def check_drives(self, fb) -> Verdict | None:
        """A drive that reports a fault (while the cabinet is not stopped already)."""
        faulted = fb.faulted_axes
        if faulted and self.kernel.machine.state not in (State.FAULT, State.ESTOP):
            return self._fault(codes.DRIVE_FAULT, f"drive fault on axis {', '.join(map(str, faulted))}",
                               axis=faulted[0])
        return None

    def supervise_torque(self, fb, model_torque: np.ndarray) -> Verdict | None:
        """Collision detection: the drives' torque against the model's ``model_torque`` (6,)
        [N m] (while all are enabled)."""
        k = self.kernel
        col = k.collision
        if col is None:
            return None
        if not fb.enabled or k.machine.state in (State.FAULT, State.ESTOP, State.BOOTING, State.SERVO_OFF):
            col.reset()
            return None
        hit = col.check(fb.torque * self._gear, model_torque)
        if hit is None:
            return None
        name = k.robot.joint_names[hit.axis - 1]
        return self._fault(codes.COLLISION, f"collision detected on axis {hit.axis} ({name}): its torque is "
                           f"{hit.residual:+.1f} N m off the model's (threshold {hit.threshold:.1f} N m at "
                           f"{hit.sensitivity:g} % sensitivity): motion stopped", axis=hit.axis)

    def drain_master_alarms(self, stop: bool) -> Verdict | None:
        """The master's alarms (EMCY, heartbeat) for the alarm list; the first fault stops
        (``stop``: else they are only recorded). None when there are none."""
        k = self.kernel
        alarms = k.master.alarms
        if alarms.empty():                       # (nearly every cycle)
            return None
        notes, text = [], None
        while not alarms.empty():
            try:
                a = alarms.get_nowait()
            except queue.Empty:
                break
            if a.code == 0x0000:
                continue
            notes.append(AlarmNote(a.code, f"{a.meaning} ({a.source})", a.time, a.axis))
            if stop and text is None and k.machine.state not in _STOPPED:
                text = f"axis {a.axis}: 0x{a.code:04X} {a.meaning}"
        return Verdict(text, alarms=tuple(notes)) if notes else None

    def count_late(self, fb) -> Verdict | None:
        """Count this cycle's missed deadlines (``fb.late``, skipped periods): a warning line at
        most every second, an alarm (a warning: no stop) once :data:`LATE_WINDOW` periods in a
        row were missed."""
        k = self.kernel
        overruns = k.master.overruns
        skipped, self._overruns_seen = overruns - self._overruns_seen, overruns
        if not fb.late and skipped <= 0:
            self.consecutive_late = 0
            return None
        missed = 1 + max(skipped, 0)
        self.late_cycles += missed
        self.consecutive_late += missed
        self._late_unlogged += missed
        if k.time - self._late_logged_at >= LATE_LOG_INTERVAL:
            k.log(f"warning: {self._late_unlogged} late cycle(s) (the machine is busy); "
                  f"{self.late_cycles} since start")
            self._late_logged_at, self._late_unlogged = k.time, 0
        if self.consecutive_late >= LATE_WINDOW:
            return Verdict(None, alarms=(AlarmNote(
                codes.LATE_CYCLE, f"late cycles: {self.consecutive_late} periods in a row missed their deadline "
                "(the drives may lose SYNC)", k.time, severity="warning"),))
        return None
