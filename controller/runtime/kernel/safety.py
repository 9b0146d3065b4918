"""The safety monitor: what stops the robot, and the alarms that say why.

Each cycle it checks the setpoint (joint limits, the T1 speed monitor) before it is sent and
the drives' answer after (EMCY alarms, drive faults, heartbeats), applies the enabling switch's
watchdog, and counts late cycles. A late cycle is a warning in the log and the statistics; it
becomes an alarm only when :data:`LATE_WINDOW` consecutive periods are missed, well below the
drives' SYNC timeout (then the drives would notice). A fault or E-stop means a quick stop on
every drive and an interrupted program.
"""

from __future__ import annotations

import queue
from typing import TYPE_CHECKING

import numpy as np

from controller.runtime.kernel import alarm_list as codes
from controller.runtime.kernel.operating_modes import T1_TCP_SPEED, ModeRules
from controller.runtime.kernel.states import State

if TYPE_CHECKING:
    from controller.runtime.kernel.motion_kernel import MotionKernel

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


class SafetyMonitor:
    """Supervision of one kernel (see the module docstring)."""

    def __init__(self, kernel: "MotionKernel"):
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

    # --- before the setpoint goes out ----------------------------------------------------------

    def poll_enabling(self, now: float) -> None:
        k = self.kernel
        if k.enabling.poll(now):
            why = (f"enabling switch released by its watchdog (no refresh for {k.enabling.watchdog:g} s)")
            k.enabling_reason = "watchdog"
            k.log(why)                       # shown as what it is, whether or not anything moved
            self.enabling_dropped(why)

    def enabling_dropped(self, why: str) -> None:
        k = self.kernel
        if ModeRules.of(k.mode).needs_enabling:
            k.supervisor.stop(why)

    def check_setpoint(self, q: np.ndarray) -> np.ndarray:
        """The setpoint to send: ``q``, or clipped to the limits (and a fault) beyond them."""
        k = self.kernel
        moving = k.machine.state in _MOVING
        reduced = moving and ModeRules.of(k.mode).reduced_speed
        # six joints: plain floats compare faster than numpy calls on six-element arrays
        if not reduced and all(lower <= x <= upper and -step <= x - p <= step for x, p, (lower, upper, step)
                               in zip(q.tolist(), k.supervisor.q_prev.tolist(), self._bounds)):
            return q       # finite (NaN fails every comparison), in its limits, no jump
        lim = k.robot.limits
        if not np.all(np.isfinite(q)):
            q = k.supervisor.q_prev.copy()
            k.supervisor.q_cmd = q
            self.fault(codes.JOINT_LIMIT, "setpoint not finite: motion stopped (this is a bug)")
            return q
        step = np.abs(q - k.supervisor.q_prev)
        too_fast = step > lim.velocity * k.period * STEP_MARGIN + 1e-9
        if np.any(too_fast) and moving:
            bad = int(np.argmax(too_fast))
            q = k.supervisor.q_prev.copy()
            k.supervisor.q_cmd = q
            self.fault(codes.JOINT_LIMIT, f"setpoint step of {k.robot.joint_names[bad]} beyond its velocity "
                       f"limit ({np.degrees(step[bad]) / k.period:.0f} deg/s): motion stopped", axis=bad + 1)
            return q
        if not lim.within(q, tol=1e-6):
            bad = int(np.argmax((q < lim.lower - 1e-6) | (q > lim.upper + 1e-6)))
            q = np.clip(q, lim.lower, lim.upper)
            k.supervisor.q_cmd = q
            self.fault(codes.JOINT_LIMIT, f"setpoint beyond the limit of {k.robot.joint_names[bad]}: "
                       "motion stopped", axis=bad + 1)
            return q
        if reduced:
            p = k.robot.fk(np.stack([k.supervisor.q_prev, q]))[:, :3, 3]
            v = float(np.linalg.norm(p[1] - p[0])) / k.period
            if v > T1_MONITOR:
                self.fault(codes.T1_SPEED, f"T1 speed monitor: TCP at {v * 1e3:.0f} mm/s, above "
                           f"{T1_TCP_SPEED * 1e3:.0f} mm/s")
        return q

    # --- after the drives answered -------------------------------------------------------------

    def monitor(self, fb) -> None:
        k = self.kernel
        self.drain_master_alarms(stop=True)
        faulted = fb.faulted_axes
        if faulted and k.machine.state not in (State.FAULT, State.ESTOP):
            self.fault(codes.DRIVE_FAULT, f"drive fault on axis {', '.join(map(str, faulted))}", axis=faulted[0])
        self.supervise_torque(fb)
        self.count_late(fb)
        if k.machine.state in (State.SERVO_OFF, State.FAULT, State.ESTOP, State.BOOTING):
            k.supervisor.hold_actual(fb.position)

    def supervise_torque(self, fb) -> None:
        """Collision detection: the drives' torque against the model's (while all are enabled)."""
        k = self.kernel
        col = k.collision
        if col is None:
            return
        if not fb.enabled or k.machine.state in (State.FAULT, State.ESTOP, State.BOOTING, State.SERVO_OFF):
            col.reset()
            return
        hit = col.check(fb.torque * k._gear, k.feedforward.supervised(fb.velocity))
        if hit is not None:
            name = k.robot.joint_names[hit.axis - 1]
            self.fault(codes.COLLISION, f"collision detected on axis {hit.axis} ({name}): its torque is "
                       f"{hit.residual:+.1f} N m off the model's (threshold {hit.threshold:.1f} N m at "
                       f"{hit.sensitivity:g} % sensitivity): motion stopped", axis=hit.axis)

    def drain_master_alarms(self, stop: bool) -> None:
        """The master's alarms (EMCY, heartbeat) into the alarm list; a fault stops (``stop``)."""
        k = self.kernel
        alarms = k.master.alarms
        while not alarms.empty():                # (nearly every cycle: no exception raised)
            try:
                a = alarms.get_nowait()
            except queue.Empty:
                return
            if a.code == 0x0000:
                continue
            k.alarms.raise_alarm(a.code, f"{a.meaning} ({a.source})", a.time, axis=a.axis)
            if stop and k.machine.state not in (State.FAULT, State.ESTOP, State.BOOTING):
                self.fault(None, f"axis {a.axis}: 0x{a.code:04X} {a.meaning}")

    def count_late(self, fb) -> None:
        """Count this cycle's missed deadlines (``fb.late``, skipped periods): a warning line at
        most every second, an alarm once :data:`LATE_WINDOW` periods in a row were missed."""
        k = self.kernel
        overruns = getattr(k.master.clock, "overruns", 0)
        skipped, self._overruns_seen = overruns - self._overruns_seen, overruns
        if not getattr(fb, "late", False) and skipped <= 0:
            self.consecutive_late = 0
            return
        missed = 1 + max(skipped, 0)
        self.late_cycles += missed
        self.consecutive_late += missed
        self._late_unlogged += missed
        if k.time - self._late_logged_at >= LATE_LOG_INTERVAL:
            k.log(f"warning: {self._late_unlogged} late cycle(s) (the machine is busy); "
                  f"{self.late_cycles} since start")
            self._late_logged_at, self._late_unlogged = k.time, 0
        if self.consecutive_late >= LATE_WINDOW:
            k.alarms.raise_alarm(codes.LATE_CYCLE, f"late cycles: {self.consecutive_late} periods in a row "
                                 "missed their deadline (the drives may lose SYNC)", k.time, severity="warning")

    # --- stops ---------------------------------------------------------------------------------

    def fault(self, code: int | None, text: str, axis: int | None = None) -> None:
        """Enter FAULT: alarm, safe stop (quick stop on every drive), program interrupted."""
        k = self.kernel
        if code is not None:
            k.alarms.raise_alarm(code, text, k.time, axis=axis)
        if k.machine.state in (State.FAULT, State.ESTOP, State.BOOTING):
            return
        k.supervisor.interrupt()
        k.master.quick_stop()
        k.hold_reason = text
        k.machine.go(State.FAULT, text)

    def estop(self) -> None:
        k = self.kernel
        if k.machine.state == State.ESTOP:
            return
        k.supervisor.interrupt()
        k.alarms.raise_alarm(codes.ESTOP, "E-stop pressed: quick stop on every drive", k.time)
        k.hold_reason = "E-stop pressed"
        k.machine.go(State.ESTOP, "E-stop pressed")     # from now on no setpoint moves
        k.master.quick_stop()

    def control_lost(self, why: str) -> None:
        k = self.kernel
        k.enabling.release()
        k.enabling_reason = "control lost"
        k.alarms.raise_alarm(codes.CONTROL_LOST, f"{why}: motion stopped", k.time, severity="warning")
        k.supervisor.stop(why)
