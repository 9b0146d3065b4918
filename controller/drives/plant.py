"""The rigid-body plant: the six axes integrated together with the arm's dynamics.

A drop-in for :class:`~controller.drives.axis.AxisBank` (same ``step`` / ``reset`` / ``q`` / ``w`` /
``torque``), selected with ``plant="dynamics"``. Where the inertia-only bank moves each axis as a
lone inertia ``J``, this one moves the arm: ``M(q) qdd + C(q, qd) qd + g(q) = tau - friction +
J(q)^T w_ext`` (Pinocchio's ``aba`` on :class:`~controller.robot.dynamics.ArmDynamics`: links,
rotor inertia through the gears, payload), with

- each drive's own cascade (P position loop with 100 % velocity feed-forward, PI velocity loop
  tuned for its nominal inertia, the torque offset 0x60B2 added; tuned as on the arm:
  :meth:`~controller.drives.axis.AxisParameters.on_arm`), run at :data:`SERVO_STEP` (the
  drive's servo rate) and saturated at its peak torque, the integrator held while saturated.
  Without the controller's torque feed-forward the velocity loop's integrator has to build the
  arm's torque (inertia, gravity, friction) out of a following error; with it the loops only
  correct what the model misses;
- friction: viscous, Coulomb and the gear's efficiency loss (:func:`friction_torque`);
- an external wrench at a point of the flange (``wrench``, ``wrench_point``: a collision);
- holding brakes: closed while the drive is not powered; on enable the drive holds the brake
  closed for :data:`BRAKE_RELEASE_TIME` with its integrator preloaded with the gravity torque,
  then releases; on disable it closes at once (the drives close it only after their stop
  ramp, because they stay powered during it). A closed brake locks its joint. A failed brake
  (``brake_failed``) does not hold: the arm sags; ``brake_slip`` says how far it has gone.

Integration: semi-implicit Euler at :data:`SERVO_STEP`, with the velocity loop's damping
(trapezoidal, :data:`IMPLICIT_LOOP`) and the friction's slope (backward, :data:`IMPLICIT_FRICTION`)
taken implicitly (folded into Pinocchio's ``armature``, so one ``aba`` call per sub-step solves
``(M + dt D) dqd = dt (tau - h)``); the loop's integrator sums the same velocity error its
proportional part acts on (no bias under acceleration); a locked joint gets an armature of
:data:`LOCKED_ARMATURE`. Deterministic: the same inputs give the same floats.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from controller.drives.axis import init_axes
from controller.robot.dynamics import (NO_PAYLOAD, SMOOTHING_VELOCITY, ArmDynamics, Payload,
                                       tcp_forces)

SERVO_STEP = 1.0e-3          # [s] the drives' velocity-loop period (1 kHz, assumed)
BRAKE_RELEASE_TIME = 0.10    # [s] from enable to brake open (assumed, typical 50-150 ms)
#: Share of the velocity loop's damping taken at the end of a sub-step: 0.5, the trapezoid, so
#: that the loop (its P and I parts alike) sees the sub-step's mean velocity, as a drive whose
#: velocity loop runs at several kHz does (1, backward Euler, made the loop see the velocity
#: 1 ms early: under acceleration its integrator then carried a bias ``J wv a dt / 2`` and the
#: axis ran ahead by ``a dt / (2 Kp)``, against a correct torque feed-forward).
IMPLICIT_LOOP = 0.5
#: Share of the friction's slope taken at the end of a sub-step: 1 (backward Euler), the
#: smoothed Coulomb friction is stiff near rest and must not ring there.
IMPLICIT_FRICTION = 1.0
LOCKED_ARMATURE = 1.0e12     # [kg m^2] a joint held by its brake or a block
BRAKE_SLIP_FAULT = math.radians(0.5)   # [rad] a closed brake that let its joint move this far
#: [rad] the mechanical end stops sit this far beyond each joint's software limits (assumed; the
#: vendors put them a few degrees out: ABB's IRB 120 axis 1 +-165 deg software, +-170 deg stops).
HARD_STOP_MARGIN = math.radians(3.0)
#: [rad] a stop's buffer compresses this far under the joint's peak torque (assumed, a stiff
#: rubber buffer), with :data:`HARD_STOP_DAMPING` of critical damping on the axis's nominal inertia.
HARD_STOP_DEFLECTION = math.radians(0.5)
HARD_STOP_DAMPING = 0.7
#: The spread (one standard deviation) of each servo sample's measured motor torque as a share
#: of the rated torque (assumed: current sensing noise of a servo drive); the reported 0x6077 is
#: the mean over the period's sub-steps, so its spread is this over sqrt(sub-steps). Seeded:
#: a lockstep run repeats bit for bit.
TORQUE_NOISE = 0.5e-3
TORQUE_NOISE_SEED = 6077
NOISE_BATCH = 64             # periods of noise drawn from the generator in one call


class RigidBodyBank:
    """Six axes of one arm stepped together one interpolation period at a time.

    Parameters
    ----------
    params : sequence of AxisParameters, length 6
        The drives' loop tuning and limits (as for the inertia-only bank); with ``arm_tuning``
        (the default) each as tuned on the arm (:meth:`AxisParameters.on_arm`: 100 % velocity
        feed-forward, loops no stiffer than 50 Hz / 40 /s), which ``params`` then holds.
    period : float
        Interpolation period [s].
    dynamics : ArmDynamics
        The arm (use :meth:`of_robot`).
    friction : bool
        Off for tests of the integrator (energy conservation).
    arm_tuning : bool
        Off: the loops exactly as ``params`` give them (the robot file's rigid-load tuning).

    Attributes
    ----------
    q, w : ndarray (6,)
        Joint position [rad] and velocity [rad/s].
    torque : ndarray (6,)
        Motor torque [N m] (joint torque / gear ratio), the mean over the last period.
    saturated : ndarray of bool (6,)
    offset : ndarray (6,)
        Torque offset added to each loop's output [N m at the joint] (CiA 402 0x60B2).
    wrench : ndarray (6,) or None
        External ``[f, m]`` [N, N m] in world axes acting on the arm at ``wrench_point`` (3,) [m, flange].
    brake_closed, brake_failed : ndarray of bool (6,)
    brake_slip : ndarray (6,)
        [rad] moved since the brake last closed.
    """

    def __init__(self, params, period: float, dynamics: ArmDynamics, friction: bool = True,
                 arm_tuning: bool = True, hard_stops: np.ndarray | None = None, noise: bool = True):
        init_axes(self, [p.on_arm() for p in params] if arm_tuning else params)
        n = self.n
        if n != dynamics.model.nv:
            raise ValueError(f"{n} axes for a model of {dynamics.model.nv} joints")
        self._Jwv, self._Jki = self.J * self.wv, self.J * self.ki
        self.friction = friction
        self.offset = np.zeros(n)
        self.wrench: np.ndarray | None = None
        self.wrench_point = np.zeros(3)
        self.brake_closed = np.ones(n, dtype=bool)
        self.brake_failed = np.zeros(n, dtype=bool)
        self.brake_slip = np.zeros(n)
        self._release_at = np.full(n, math.inf)   # simulated time the brake opens
        self._powered = np.zeros(n, dtype=bool)
        self._brake_q = np.zeros(n)
        self.time = 0.0
        stops = np.array([[-math.inf] * n, [math.inf] * n]) if hard_stops is None else \
            np.array(hard_stops, dtype=float)
        if stops.shape != (2, n) or not np.all(stops[0] < stops[1]):
            raise ValueError(f"hard_stops must be (2, {n}) [rad], lower below upper, got {stops!r}")
        self.hard_stops = stops
        self._stop_stiffness = self.limit / HARD_STOP_DEFLECTION
        self._stop_damping = 2.0 * HARD_STOP_DAMPING * np.sqrt(self._stop_stiffness * self.J)
        self.at_hard_stop = np.zeros(n, dtype=bool)
        #: (6,) [N m at the motor] the spread of each servo sample's measured torque, or None
        self.torque_noise = TORQUE_NOISE * np.array([p.rated_torque for p in self.params]) if noise else None
        self._noise = np.random.default_rng(TORQUE_NOISE_SEED)
        self._draws, self._drawn = np.zeros((NOISE_BATCH, n)), NOISE_BATCH   # drawn; how many used
        self.set_dynamics(dynamics)
        self.set_period(period)

    @classmethod
    def of_robot(cls, robot, params, period: float, payload: Payload = NO_PAYLOAD,
                 friction: bool = True, arm_tuning: bool = True, noise: bool = True) -> "RigidBodyBank":
        """The arm of ``robot`` with its hard stops :data:`HARD_STOP_MARGIN` beyond its limits."""
        stops = np.array([[j.lower - HARD_STOP_MARGIN for j in robot.joints],
                          [j.upper + HARD_STOP_MARGIN for j in robot.joints]])
        return cls(params, period, ArmDynamics.of_robot(robot, payload), friction, arm_tuning, stops, noise)

    def set_dynamics(self, dynamics: ArmDynamics) -> None:
        self.dynamics = dynamics
        self._model = dynamics.model.copy()   # its armature changes during a step
        self._data = self._model.createData()
        self._armature = dynamics.model.armature.copy()
        if hasattr(self, "period"):
            self._prepare()

    @property
    def payload(self) -> Payload:
        return self.dynamics.payload

    def set_payload(self, payload: Payload) -> None:
        """Carry ``payload`` from the next period on (what is on the flange, not what the
        controller believes: they differ when a program's LOAD is wrong)."""
        self.set_dynamics(self.dynamics.with_payload(payload))

    def set_period(self, period: float) -> None:
        if not period > 0:
            raise ValueError(f"period must be positive, got {period}")
        self.period = float(period)
        self.substeps = max(1, math.ceil(self.period / SERVO_STEP - 1e-9))
        self._prepare()

    def _prepare(self) -> None:
        """The per-axis constants of a period and of its sub-steps as Python floats, one tuple
        per axis in the order they are unpacked (they change only with the period, the tuning
        or the model; the parameters' arrays are not changed in place)."""
        dt = self.period / self.substeps
        dyn, K, C = self.dynamics, self._stop_stiffness, self._stop_damping
        self._period_constants = tuple(zip(
            self.kp.tolist(), self.kff.tolist(), self._Jki.tolist(), self._armature.tolist(),
            self.limit.tolist(), self.N.tolist()))
        self._axis_constants = tuple(zip(
            self.kp.tolist(), self._Jwv.tolist(), self.limit.tolist(),
            (self.kp * (0.5 * dt) + 1.0).tolist(), (IMPLICIT_LOOP * dt * self._Jwv).tolist(),
            dyn.coulomb.tolist(), dyn.viscous.tolist(), (1.0 - dyn.efficiency).tolist(),
            self.hard_stops[0].tolist(), self.hard_stops[1].tolist()))
        self._update_constants = tuple(zip((IMPLICIT_LOOP * self._Jwv).tolist(), (self._Jki * dt).tolist()))
        self._stop_constants = tuple(zip(K.tolist(), C.tolist(), (K * dt * dt + C * dt).tolist()))
        #: (6,) [N m at the motor] the spread of the period's mean measured torque, or None
        self._period_noise = None if self.torque_noise is None else self.torque_noise / math.sqrt(self.substeps)

    def reset(self, q: np.ndarray) -> None:
        """Stand still at ``q`` (6,) [rad], brakes closed."""
        self.q = np.array(q, dtype=float)
        self.w[:] = 0.0
        self.z[:] = 0.0
        self.r = self.q.copy()
        self.torque[:] = 0.0
        self.saturated[:] = False
        self.brake_closed[:] = True
        self._brake_q = self.q.copy()
        self.brake_slip[:] = 0.0

    # --- brakes ----------------------------------------------------------------------------

    def _brakes(self, powered: np.ndarray) -> None:
        if not np.count_nonzero(self.brake_closed) and powered.tobytes() == self._powered.tobytes():
            return           # every brake open and stays so: nothing changes (the same six bools)
        rising = powered & ~self._powered
        falling = ~powered & self._powered
        self._release_at[rising] = self.time + BRAKE_RELEASE_TIME
        if falling.any():
            self.brake_closed |= falling
            self._release_at[falling] = math.inf
            self._brake_q[falling] = self.q[falling]
            self.brake_slip[falling] = 0.0
        opening = self.brake_closed & powered & (self.time >= self._release_at - 1e-12)
        self.brake_closed &= ~opening
        holding = self.brake_closed & powered & ~self.brake_failed
        if holding.any():   # preload: the loop carries the gravity torque before the brake opens
            g = pin.computeGeneralizedGravity(self._model, self._data, self.q)
            self.z[holding] = ((g - self.offset) / (self.J * self.ki))[holding]
        self._powered = powered.copy()

    # --- one period ------------------------------------------------------------------------

    def step(self, target: np.ndarray, powered: np.ndarray, blocked: np.ndarray | None = None,
             torque: np.ndarray | None = None) -> None:
        """Advance one period towards ``target`` (6,) [rad] (see :meth:`AxisBank.step`):
        ``powered`` (6,) bool, ``blocked`` (6,) bool joints held mechanically, ``torque`` (6,)
        [N m at the joint, NaN for position-controlled axes] for torque-controlled axes.

        The sub-steps work on the six axes as Python floats (each axis's loop, friction and
        hard stop a few scalar operations) around one Pinocchio ``aba`` call: for six numbers
        that is some three times faster than numpy's per-call overhead (bench_dynamics.py)."""
        if (self.wrench is None and not np.count_nonzero(powered) and not np.count_nonzero(self._powered)
                and not np.count_nonzero(self.w) and np.count_nonzero(self.brake_closed) == self.n
                and not np.count_nonzero(self.brake_failed)):
            # every drive off and off before, every brake closed and sound, the arm at rest: the
            # period stands still (below, the same in more calls; the servo-off cell's usual state)
            self._stand_still()
            return
        target = np.asarray(target, dtype=float)
        powered = np.asarray(powered, dtype=bool)
        self._brakes(powered)
        locked = self.brake_closed & ~self.brake_failed
        if blocked is not None:
            locked = locked | (blocked & powered)
        on, held = powered.tolist(), locked.tolist()
        if not any(on) and all(held) and self.wrench is None and not np.count_nonzero(self.w):
            self._stand_still()          # servo off, every brake holding: nothing moves
            return
        tmode = None if torque is None or not (given := ~np.isnan(torque) & powered).any() else given
        target = np.where(powered if tmode is None else powered & ~tmode, target, self.q)
        steps, period = self.substeps, self.period
        dt = period / steps
        # per axis, the same operations as on the arrays, on floats: ev = kp (ref - q_mid) +
        # kff dr - w with ref and q_mid = q + dt/2 w at mid-sub-step; u the integral's torque
        # and the offset; the armature without the damping (a locked joint's added)
        c, c_step, u, base = [], [], [], []
        for (kp, kff, Jki, armature, _, _), t, r, z, offset, lock in zip(
                self._period_constants, target.tolist(), self.r.tolist(), self.z.tolist(),
                self.offset.tolist(), held):
            dr = (t - r) / period
            c.append(kp * (r + 0.5 * dr * dt) + kff * dr)
            c_step.append(kp * dr * dt)
            u.append(Jki * z + offset)
            base.append(armature + LOCKED_ARMATURE * lock)
        if tmode is None:
            looped, fixed = on, None
        else:
            looped, fixed = (powered & ~tmode).tolist(), [x if t else None for x, t in
                                                          zip(np.nan_to_num(torque).tolist(), tmode.tolist())]
        q, w = self.q.tolist(), self.w.tolist()
        applied, saturated, hit = self._substeps(steps, dt, q, w, c, c_step, u, on, looped, fixed,
                                                 [not x for x in held], base)
        z, motor = [], []
        for (_, _, Jki, _, limit, N), ui, offset, a in zip(self._period_constants, u, self.offset.tolist(), applied):
            z.append((ui - offset) / Jki)
            mean = a / steps
            motor.append((limit if mean > limit else -limit if mean < -limit else mean) / N)
        self.q, self.w, self.z, self.r, self.torque = np.array(q), np.array(w), np.array(z), target, np.array(motor)
        self.saturated = np.array([s and p for s, p in zip(saturated, on)])
        self.at_hard_stop = np.array(hit)
        self.time += period
        if not all(on):
            closed = self.brake_closed & ~powered
            self.brake_slip = np.where(closed, np.abs(self.q - self._brake_q), 0.0)
        elif np.count_nonzero(self.brake_slip):
            self.brake_slip = np.zeros(self.n)

    def _substeps(self, steps: int, dt: float, q: list, w: list, c: list, c_step: list, u: list,
                  on: list, looped: list, fixed: list | None, unlocked: list,
                  base: list) -> tuple[list, list, list]:
        """The period's ``steps`` sub-steps of ``dt`` [s] on the axes as Python floats, in place
        on ``q``, ``w`` [rad, rad/s], the loops' ``c`` (their error's constant part) and ``u``
        (the integral's torque and the offset) [N m]; per axis ``on`` (powered), ``looped``
        (position controlled), ``fixed`` (the torque of a torque-controlled axis, else None;
        None: no axis is), ``unlocked``, ``base`` (armature without damping). Returns per axis
        the torque applied summed over the sub-steps [N m], whether it saturated, whether it
        hit a hard stop.

        Each axis's update from the last sub-step's accelerations and its forces for the next
        one are one pass over the axes (the same operations in the same order as two passes:
        the floats come out the same)."""
        n, rows = self.n, range(self.n)
        axes, updates, stops = self._axis_constants, self._update_constants, self._stop_constants
        model, data, wrench = self._model, self._data, self.wrench
        friction, inv_vs, fdt = self.friction, 1.0 / SMOOTHING_VELOCITY, IMPLICIT_FRICTION * dt
        half_dt, IL = 0.5 * dt, IMPLICIT_LOOP
        applied = [0.0] * n
        saturated = [False] * n
        hit = [False] * n
        tau, ev, active = [0.0] * n, [0.0] * n, [False] * n
        drive, armature = [0.0] * n, [0.0] * n
        qdd = None
        for step in range(steps + 1):
            last = step == steps
            for i in rows:
                wi = w[i]
                if qdd is not None:              # the last sub-step's accelerations
                    wn = wi + dt * qdd[i] if unlocked[i] else 0.0
                    dw = wn - wi
                    # the velocity error the loop acted on (the implicit share of the velocity
                    # change included): what the drive applied and what its integrator sums
                    if active[i]:
                        IL_Jwv, u_gain = updates[i]
                        applied[i] += tau[i] - IL_Jwv * dw
                        u[i] += u_gain * (ev[i] - IL * dw)
                    else:
                        applied[i] += tau[i]
                    q[i] += half_dt * (wi + wn)
                    w[i] = wi = wn
                    c[i] += c_step[i]
                    if last:
                        continue
                kp, Jwv, L, b, loop_damping, coulomb, viscous, slack, lo, hi = axes[i]
                qi = q[i]
                e = c[i] - kp * qi - b * wi
                command = Jwv * e + u[i] if fixed is None or fixed[i] is None else fixed[i]
                over = command > L or command < -L
                t = (L if command > L else -L if command < -L else command) if on[i] else 0.0
                if over:
                    saturated[i] = True
                act = looped[i] and not over           # the loop's damping acts (implicitly)
                damping = loop_damping if act else 0.0
                if friction:
                    th = math.tanh(wi * inv_vs)
                    level = coulomb + slack * abs(t)
                    d = t - viscous * wi - level * th
                    damping += fdt * (viscous + level * (1.0 - th * th) * inv_vs)
                else:
                    d = t
                x = qi + dt * wi                        # a hard stop pushes back (implicitly)
                if x < lo or x > hi:
                    K, C, stop_implicit = stops[i]
                    stop = lo if x < lo else hi
                    push = -K * (x - stop) - C * wi
                    if (push > 0.0) == (x < lo):        # it pushes, never pulls
                        d += push
                        damping += stop_implicit
                        hit[i] = True
                tau[i], ev[i], active[i] = t, e, act
                drive[i] = d
                armature[i] = base[i] + damping
            if last:
                break
            model.armature = np.array(armature)
            qa, wa = np.array(q), np.array(w)
            if wrench is not None:
                qdd = pin.aba(model, data, qa, wa, np.array(drive),
                              tcp_forces(self.dynamics, qa, wrench, self.wrench_point)).tolist()
            else:
                qdd = pin.aba(model, data, qa, wa, np.array(drive)).tolist()
        return applied, saturated, hit

    def _stand_still(self) -> None:
        """A period with every drive off and every brake holding an arm at rest: what
        :meth:`step` would give, without integrating (the servo-off cell's usual state)."""
        self.r = self.q.copy()
        self.torque = np.zeros(self.n)
        self.saturated = np.zeros(self.n, dtype=bool)
        self.at_hard_stop = np.zeros(self.n, dtype=bool)
        self.time += self.period
        self.brake_slip = np.abs(self.q - self._brake_q)

    def measured_torque(self) -> np.ndarray:
        """(6,) [N m at the motor] the period's torque as the drive measures it: :attr:`torque`
        plus the sensing noise (:data:`TORQUE_NOISE`, the period's mean of its sub-steps); the
        seeded generator's next numbers on each call (drawn :data:`NOISE_BATCH` periods at a time)."""
        if self._period_noise is None:
            return self.torque
        k = self._drawn
        if k == NOISE_BATCH:    # the generator's next periods at once: the same numbers in turn
            self._draws, k = self._noise.standard_normal((NOISE_BATCH, self.n)), 0
        self._drawn = k + 1
        return self.torque + self._draws[k] * self._period_noise

    @property
    def brake_slipping(self) -> np.ndarray:
        """(6,) bool: a closed brake has let its joint move more than :data:`BRAKE_SLIP_FAULT`."""
        return self.brake_slip > BRAKE_SLIP_FAULT
