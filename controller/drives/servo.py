"""The drive's servo side: mode of operation, set-points, actual values, and the exchange with its axis.

One part of an :class:`~controller.drives.emulated_drive.EmulatedDrive`. Each period it hands
the drive set's axis model the position to reach (:meth:`Servo.demand`: the CSP target, the
present reference of the profile generator :class:`~controller.drives.cia402_modes.Motion`, or a
torque in CST) and takes the axis's new state back (:meth:`Servo.settle`: 0x6064, 0x606C, 0x6077,
the monitoring bits of the statusword, the following error and the software limits).
"""

from __future__ import annotations

from controller.fieldbus import cia402 as sm

PP, PV, HM, CSP, CSV, CST = 1, 3, 6, 8, 9, 10
FOLLOWING_ERROR = 0x8611
SOFTWARE_LIMIT = 0x8612
# the settle path's constants as module globals (one lookup each)
_ENABLED, _FAULT_REACTION = sm.OPERATION_ENABLED, sm.FAULT_REACTION_ACTIVE
_SW_INTERNAL_LIMIT, _SW_FOLLOWING, _SW_FOLLOWING_ERROR = sm.SW_INTERNAL_LIMIT, sm.SW_FOLLOWING, sm.SW_FOLLOWING_ERROR


class Servo:
    """Mode, target and actual values of one drive (drive units: increments, per mille)."""

    def __init__(self, node):
        self.node = node
        self.mode = 0
        self.target = 0
        self.position = 0
        self.velocity = 0
        self.torque = 0
        self.demand_position = 0
        self.velocity_demand = 0               # 0x606B [increments/s]
        self.torque_command = 0                # 0x6074 [per mille]: CST's set value, else the loop's
        self.offset = 0                        # 0x6064 = joint angle x increments + offset
        self.homed = False
        self.torque_demand: float | None = None   # CST: joint torque [N m]; None: position control
        self.blocked = False                   # an injected following error: the axis is held
        self.fe_since: float | None = None     # the following error is beyond its window since
        # CSP between SYNCs: the set-points of the last two SYNCs and when the last came [s]
        self.sync_target = 0
        self.previous_target = 0
        self.sync_time: float | None = None

    def reset(self) -> None:
        """Power-up: no mode, everything at 0 (the encoder then powers up)."""
        self.mode = 0
        self.target = 0
        self.position = 0
        self.velocity = 0
        self.torque = 0
        self.demand_position = 0
        self.velocity_demand = 0
        self.torque_command = 0
        self.homed = False
        self.offset = 0
        self.sync_time = None

    def on_sync(self, now: float) -> None:
        """A SYNC latched the cyclic set-point: CSP interpolates from the previous one."""
        self.previous_target = self.sync_target if self.sync_time is not None else self.target
        self.sync_target = self.target
        self.sync_time = now

    def _csp_goal(self, t: float) -> int | float:
        """The CSP position for the end of an axis step from ``t`` that no SYNC paces: the
        set-points interpolated over the SYNC interval actually observed, as at ``t`` (one
        interval and one step behind: known before the next SYNC), the target itself where it
        came without SYNC."""
        if self.sync_time is None or self.target != self.sync_target:
            return self.target
        node = self.node
        interval = node.drive_set.cycle.clock.sync_interval or node.period
        share = (t - self.sync_time) / interval
        if share >= 1.0:
            return self.target
        return self.previous_target + (self.sync_target - self.previous_target) * max(0.0, share)

    @property
    def current(self) -> int:
        """0x6078 [per mille of the rated current]: the motor is modelled linear (a torque
        constant), so it reads as 0x6077."""
        return self.torque

    @property
    def following_error(self) -> int:
        """0x60F4 [increments]."""
        return self.demand_position - self.position

    def set_mode(self, mode: int) -> None:
        """0x6060: switch the mode of operation (also while enabled: the new mode's generator
        starts from the present reference, so the axis does not jump)."""
        if mode == self.mode:
            return
        self.mode = mode
        motion = self.node.motion
        motion.clear()
        if self.node.drive_set is not None:
            motion.take_reference()
            if mode == CSP:
                self.target = round(motion.p)
            motion.refresh_status()              # the new mode's bits within this drive cycle

    def encoder_power_up(self) -> None:
        """An absolute encoder knows where it is (homed, 0x6064 = joint angle x increments);
        an incremental one (0x2011 = 1, homing required) counts from 0 where it powered up and
        gives no valid position until homed."""
        node = self.node
        self.homed = not node.homing_required
        self.offset = 0
        if node.drive_set is None:
            return
        q = node.drive_set.axis_position(node.axis_index)
        if node.homing_required:
            self.offset = -round(q * node.increments_per_rad)
        # 0x6064 is right from power-up, before the drive's first step (a master that presets a
        # target from the actual position, or a homing that starts at once, reads where it is)
        self.position = round(q * node.increments_per_rad) + self.offset
        self.demand_position = self.position

    def set_position_offset(self, offset: int) -> None:
        """Homing done: 0x6064 = joint angle x increments + ``offset`` from now on."""
        self.position += offset - self.offset
        self.demand_position += offset - self.offset
        self.target += offset - self.offset
        self.offset = offset
        self.homed = True

    def set_torque(self, torque: float | None) -> None:
        """Torque control on (joint N m) or off; the drive set steps torque axes only while any is."""
        self.torque_demand = torque
        node = self.node
        if node.drive_set is not None:
            (node.drive_set.torque_axes.discard if torque is None else node.drive_set.torque_axes.add)(
                node.axis_index)

    def demand(self, q_now: float, t: float = 0.0, at_sync: bool = True, substeps: int = 1) -> float:
        """The position [rad] the axis is to reach at the end of the period from ``t`` [s]
        (and, in torque mode, :attr:`torque_demand` [N m at the joint]); ``at_sync``: the step
        is paced by SYNC; ``substeps``: drive cycles in the period (profile generators)."""
        node = self.node
        motion = node.motion
        state = node.power.state
        if state == _ENABLED and self.mode == CSP and motion.stop_decel is None:
            if not self.homed:                       # no valid position: hold
                self.demand_position = self.position
                return q_now
            if node.limit_min < node.limit_max and not node.limit_min <= self.target <= node.limit_max:
                node.errors.fault(SOFTWARE_LIMIT, node.watchdogs.last_sync or 0.0)
                return q_now
            goal = self.target if at_sync else self._csp_goal(t)
            self.velocity_demand = round((goal - self.demand_position) / node.period)
            self.demand_position = round(goal)
            return (goal - self.offset) / node.increments_per_rad
        if not node.power.powered:
            self.set_torque(None)
            self.demand_position = self.position
            self.velocity_demand = 0
            return q_now
        if self.mode == CST and motion.stop_decel is None and state == sm.OPERATION_ENABLED:
            self.set_torque(motion.torque_demand())
            self.demand_position = self.position
            return q_now
        if self.torque_demand is not None:           # leaving torque mode: brake from here
            self.set_torque(None)
            motion.take_reference()
        if state == sm.OPERATION_ENABLED and self.mode in (0, CSP) and motion.stop_decel is None:
            self.demand_position = self.position
            return q_now
        reference = motion.demand(t, substeps)
        self.velocity_demand = round(motion.v)
        self.demand_position = round(reference)
        return (reference - self.offset) / node.increments_per_rad

    def settle(self, q: float, w: float, motor_torque: float, saturated: bool, rated: float,
               now: float, profile_time: float) -> None:
        """After the axis step: actual values, monitoring, the drive's own state changes;
        ``profile_time`` [s] the drive's own time (the status windows 0x6068, 0x606E, 0x6070)."""
        node = self.node
        power = node.power
        ipr = node.increments_per_rad
        self.position = round(q * ipr) + self.offset
        self.velocity = round(w * ipr)
        self.torque = max(-32768, min(32767, round(1000.0 * motor_torque / rated)))
        if self.torque_demand is None:
            self.torque_command = self.torque
        flags = _SW_INTERNAL_LIMIT if saturated else 0
        motion = node.motion
        if motion.stop_decel is not None:
            if motion.v == 0.0 and abs(w) < max(motion.stop_decel * node.period / ipr, 1e-4):
                flags |= sm.SW_TARGET_REACHED
                then = motion.stop_then
                if then is not None:
                    motion.end_stop()
                    power.set_state(then)
        elif power.state == _FAULT_REACTION:
            power.set_state(sm.FAULT)
        if power.state == _ENABLED:
            error = abs(self.demand_position - self.position)
            if self.mode == CSP:
                if self.homed:
                    flags |= _SW_FOLLOWING
            else:
                flags |= motion.status_bits(profile_time)
                if (self.homed and self.mode in (PV, CSV, CST) and node.limit_min < node.limit_max
                        and not node.limit_min <= self.position <= node.limit_max):
                    power.flags = flags
                    node.errors.fault(SOFTWARE_LIMIT, now)
                    return
                if self.mode == CST:
                    error = 0
            if node.window != 0xFFFFFFFF and error > node.window:
                flags |= _SW_FOLLOWING_ERROR
                if self.fe_since is None:
                    self.fe_since = now
                if now - self.fe_since >= node.fe_timeout:
                    power.flags = flags
                    node.errors.fault(FOLLOWING_ERROR, now)
                    return
            else:
                self.fe_since = None
        power.flags = flags
