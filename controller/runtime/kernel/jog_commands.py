"""The supervisor's jog commands: a continuous jog, the kernel's half of an incremental one, a stop.

Methods of :class:`~controller.runtime.kernel.supervisor.MotionSupervisor` (this class is its
part for jogging); each runs between two cycles, in the kernel's thread, and either changes
state and returns the reply's data or raises a :class:`~controller.errors.ControllerError`
having changed nothing. The service side has done the slow half already (named tools and
frames, the incremental path's IK and planning).
"""

from __future__ import annotations

import numpy as np

from controller.errors import JogError
from controller.runtime.kernel.executor import TrajectoryExecutor
from controller.runtime.kernel.jog import ContinuousJog, JogSpec
from controller.runtime.kernel.operating_modes import check_motion_allowed
from controller.runtime.kernel.states import State


class JogCommands:
    """Jogging, as part of the motion supervisor (which owns ``jog``, ``q_cmd``, ``run``)."""

    def _jog_allowed(self, mode: str) -> None:
        """Jogging starts from idle or from a held program (T1/T2, as a vendor pendant jogs during
        a program stop); a jog already moving takes refreshes."""
        k = self.kernel
        state = k.machine.state
        if state not in (State.IDLE, State.JOGGING, State.HELD):
            k.machine.require(State.IDLE, State.HELD, action="jog")
        check_motion_allowed(k.mode, k.enabling.state, jog=True)
        if mode == "incremental" and state == State.JOGGING:
            raise JogError("jog: the robot is still jogging; wait until it stands")
        if state == State.HELD and self.run is not None and self.run.moving:
            raise JogError("jog: the held program is still stopping on its path; wait until the robot stands")

    def _start_jog(self, text: str) -> None:
        k = self.kernel
        if k.machine.state == State.HELD:
            self._leave_path_to_jog()
        self.last_message = None
        k.machine.go(State.JOGGING, text)

    def _leave_path_to_jog(self) -> None:
        """A jog starts from a held program: the program stays, off its path from now on
        (continue first returns to where it was held, as after a fault); its cycle time ends."""
        k = self.kernel
        self.run.interrupt()
        k.cycles.abort()
        k.log(f"jog from the held program {self.program_name}: continue returns to its path first")

    def jog_continuous(self, frame, axis, direction, speed, tool=None, axes=None, names=None) -> dict:
        """A continuous jog (start, or refresh while the key is held); ``tool`` (4, 4) and ``axes``
        (3, 3) are the active named tool and user frame (``names`` says which, for refreshes)."""
        k = self.kernel
        spec = JogSpec.from_command(frame, axis, direction, speed)
        self._jog_allowed("continuous")
        state = k.machine.state
        names = tuple(names) if names else (None, None)
        if isinstance(self.jog, ContinuousJog) and state == State.JOGGING:
            if self.jog.spec == spec and self.jog.names == names and not self.jog.stopping:
                self.jog.refresh(k.time)
                return {}
            raise JogError(f"jog: still stopping the {self.jog.spec.describe(k.robot)} jog; "
                           "repeat the command once it stands")
        if state == State.JOGGING:
            raise JogError("jog: an incremental jog is moving; wait for it to end or send jog_stop")
        self.jog = ContinuousJog(k.robot, spec, self.q_cmd.copy(), k.time, k.reduced_speed,
                                 tool=None if tool is None else np.asarray(tool, dtype=float),
                                 axes=None if axes is None else np.asarray(axes, dtype=float))
        self.jog.names = names
        self._start_jog(f"jog {spec.describe(k.robot)} (continuous)")
        return {}

    def jog_prepare(self) -> dict:
        """Before an incremental jog is planned: may it start, and from where."""
        self._jog_allowed("incremental")
        return {"q": self.q_cmd.tolist(), "reduced": self.kernel.reduced_speed}

    def jog_path(self, q_start, t, q, rate, accel, text, supervision=None) -> dict:
        """Start a planned incremental jog (from ``jog_prepare``'s ``q``); ``supervision``: six
        collision sensitivities [%] from now until ``end_jog_section`` (load identification: the
        model does not know the load yet), None: the cabinet's."""
        self._jog_allowed("incremental")
        if not np.array_equal(self.q_cmd, np.asarray(q_start, dtype=float)):
            raise JogError("jog: the robot moved while the step was planned; send it again")
        self.jog = TrajectoryExecutor(np.asarray(t), np.asarray(q), None, rate, accel, initial_rate=1.0)
        self.kernel.collision_desk.jog_section = None if supervision is None else tuple(float(v) for v in supervision)
        self._start_jog(text)
        return {}

    def jog_stop(self) -> dict:
        if self.kernel.machine.state == State.JOGGING:
            self._ramp_jog_down()
        return {}
