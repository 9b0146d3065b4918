"""The Planner: motion requests + current joints → one Trajectory sampled every period.

Moves are planned in *groups*: a MOVJ alone, or consecutive Cartesian moves (MOVL, MOVC, MOVS)
joined by zones. A group starts and ends at rest; inside it the corners are blended
(:class:`~controller.planner.geometry.Blend`) and the speed never drops to zero. Each group is
one chunk of :meth:`Planner.iter_plan`; :meth:`Planner.plan` joins them. Where a zone joins a
MOVJ to its neighbour, the two chunks are blended by superposition in joint space
(:mod:`controller.planner.overlap`) and yielded as one.

Per Cartesian group (ROBOT.md errata 2, 3, 5):

1. geometry: lines, arcs, NURBS (through the points or on them as control vertices) with their
   orientation (Slerp / rotation-vector NURBS), trimmed at the zones and joined by blends;
2. IK along a grid of the path (about every ``grid_step``), refined where joints move fast: one
   continuous track from the current joints; unreachable, limit and singularity problems are
   raised here, before any motion, with the move, the place and the joint;
3. speed limits along the grid and one chain of S-curves (:mod:`controller.planner.timing`);
4. sampling at the period, IK per sample, derivatives, and a check of every sample against the
   joint velocity/acceleration limits and the TCP cap; where a sample exceeds, that stretch's
   speed is lowered and the group re-timed.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import replace
from typing import Iterable, Iterator, Sequence

import numpy as np

from controller.errors import IKError, PlanningError
from controller.motion.scurve import plan_scurve
from controller.planner.follow import Problem, first_problem, start_near, track, track_one
from controller.planner.geometry import CompositePath, relative_rotvec
from controller.planner.overlap import overlap
from controller.planner.paths import ROTATION_RHO, Move, PathBuilder, label_of
from controller.planner.requests import JointTarget, MotionRequest, MoveC, MoveJ, MoveL, MoveS
from controller.planner.timing import pieces_from_limits, time_pieces
from controller.planner.trajectory import Trajectory, concatenate, derivatives
from controller.robot import RobotModel

T1_SPEED = 0.250
"""TCP speed cap in the T1 (reduced speed) mode [m/s]."""
MIN_SPEED = 1e-3
"""Below this TCP speed [m/s] a path is not followed but refused as singular."""
_REFINE_STEP = 0.03  # [rad] a larger joint step between grid points is looked at more closely
_TRACK_TOL = 0.05    # [rad] samples farther than this from the grid's track left the branch


class Planner:
    """Plans motion requests for one robot.

    Parameters
    ----------
    robot : RobotModel
    period : float
        Interpolation period [s], 0.001 to 0.016 (4 ms by default).
    grid_step : float
        Spacing [m] of the IK grid along a path before refinement.
    """

    def __init__(self, robot: RobotModel, period: float = 0.004, *, grid_step: float = 1e-3):
        if not 0.001 - 1e-12 <= period <= 0.016 + 1e-12:
            raise ValueError(f"period must be between 0.001 and 0.016 s, got {period!r}")
        self.robot = robot
        self.period = float(period)
        self.grid_step = float(grid_step)
        self.paths = PathBuilder(robot, grid_step)
        d = robot.description
        self.tcp_speed = d.max_tcp_speed
        self.tcp_acc = d.max_tcp_acceleration
        self.tcp_jerk = d.max_tcp_jerk
        self.orientation_speed = d.max_orientation_speed
        self.lim = robot.limits

    # --- public -------------------------------------------------------------------------------

    def plan(self, requests: Sequence[MotionRequest], q_start: np.ndarray, override: float = 1.0,
             t1: bool = False) -> Trajectory:
        """Plan every request from joints ``q_start`` (6,) [rad] into one Trajectory.

        ``override`` in (0, 1] scales programmed speeds; ``t1`` caps the TCP speed at 250 mm/s.
        Raises :class:`~controller.errors.PlanningError` before producing anything if a move
        cannot be followed.
        """
        chunks = list(self.iter_plan(requests, q_start, override, t1))
        if not chunks:                       # nothing to do: the robot stays where it is
            q0 = np.asarray(q_start, dtype=float)[None, :].copy()
            return self._trajectory(np.zeros(1), q0, self.robot.flange2tcp,
                                    np.zeros(1, dtype=int), [], [])
        return concatenate(chunks)

    def iter_plan(self, requests: Iterable[MotionRequest], q_start: np.ndarray,
                  override: float = 1.0, t1: bool = False) -> Iterator[Trajectory]:
        """Plan group by group, yielding one Trajectory chunk per group (each starts at rest
        where and when the previous one ended: its first sample repeats the previous last), so a
        long program never holds every sample.

        Requests are read lazily, one group ahead (a MOVJ looks at the Cartesian group after it
        to choose an arm configuration that can follow it), so ``requests`` may be a generator
        (e.g. fed by the interpreter). A group that cannot be followed raises
        :class:`PlanningError` when it is reached, before any of its samples is yielded;
        :meth:`plan` therefore raises before returning anything.
        """
        if not 0.0 < override <= 1.0:
            raise ValueError(f"override must be in (0, 1], got {override!r}")
        q = np.asarray(q_start, dtype=float)
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q_start must be 6 finite joint values [rad], got shape {q.shape}")
        if not self.lim.within(q, tol=1e-6):
            j = int(np.argmax((q < self.lim.lower - 1e-6) | (q > self.lim.upper + 1e-6)))
            raise PlanningError(f"the start joints are outside the limits of joint {j + 1} "
                                f"({math.degrees(q[j]):.3f} deg)", reason="joint_limit", joint=j + 1)
        source = iter(requests)
        pending: deque = deque()

        def peek(k: int):
            """Request k ahead (validated on arrival), or None past the end."""
            while len(pending) <= k:
                nxt = next(source, None)
                if nxt is None:
                    return None
                self._validate(nxt)
                pending.append(nxt)
            return pending[k]

        def group_end(k: int) -> int:
            """Last index of the Cartesian group starting at k (joined by zones, same tool)."""
            while True:
                nxt = peek(k + 1)
                if nxt is None or isinstance(nxt, MoveJ) or pending[k].zone.fine \
                        or not _same_tool(pending[k].tool, nxt.tool):
                    return k
                k += 1

        t_offset = 0.0
        held: Trajectory | None = None          # the last chunk, kept to blend a MOVJ corner
        held_zone, held_joint = 0.0, False
        while (r := peek(0)) is not None:
            if isinstance(r, MoveJ):
                nxt = peek(1)
                following = [] if nxt is None or isinstance(nxt, MoveJ) else \
                    [pending[k] for k in range(1, group_end(1) + 1)]
                chunk = self._plan_movej(r, q, override, t1, following)
                last = pending.popleft()
            else:
                j = group_end(0)
                chunk = self._plan_cartesian([pending[k] for k in range(j + 1)], q, override, t1)
                for _ in range(j + 1):
                    last = pending.popleft()
            q = chunk.q[-1].copy()
            is_joint = isinstance(r, MoveJ)
            merged = None
            if held is not None and held_zone > 0 and (held_joint or is_joint):
                tool = self._tool(last)
                merged = overlap(held, chunk, held_zone, lambda x: self.robot.fk(x, tool),
                                 self._excess_for_overlap(t1))
            if merged is not None:
                held = merged
            else:
                if held is not None:
                    yield held
                    t_offset = float(held.t[-1])
                held = replace(chunk, t=chunk.t - chunk.t[0] + t_offset)
            held_zone, held_joint = last.zone.radius, isinstance(last, MoveJ)
        if held is not None:
            yield held

    # --- validation and grouping ----------------------------------------------------------

    def _validate(self, r: MotionRequest) -> None:
        def bad(msg):
            return PlanningError(msg, reason="invalid", move=label_of(r), source=r.source)
        if not isinstance(r, (MoveJ, MoveL, MoveC, MoveS)):
            raise PlanningError(f"not a motion request: {r!r}", reason="invalid")
        if not 0.0 < r.acceleration <= 1.0:
            raise bad(f"ACC must be in (0, 100] %, got {r.acceleration * 100:g} %")
        if isinstance(r, MoveJ):
            if not 0.0 < r.velocity <= 1.0:
                raise bad(f"VJ must be in (0, 100] %, got {r.velocity * 100:g} %")
        elif not r.speed > 0:
            raise bad(f"V must be > 0 mm/s, got {r.speed * 1e3:g}")
        if isinstance(r, MoveS):
            if len(r.points) < 1:
                raise bad("MOVS needs at least one point")
            if r.mode not in ("interpolate", "control"):
                raise bad(f"MOVS mode must be 'interpolate' or 'control', got {r.mode!r}")

    def _tool(self, r: MotionRequest) -> np.ndarray:
        return self.robot.flange2tcp if r.tool is None else np.asarray(r.tool, dtype=float)

    # --- MOVJ -----------------------------------------------------------------------------

    def _plan_movej(self, r: MoveJ, q0: np.ndarray, override: float, t1: bool,
                    following: list) -> Trajectory:
        tool = self._tool(r)
        label = label_of(r)
        q1 = self._joint_target(r, q0, tool, label, following)
        dq = q1 - q0
        dist = np.abs(dq)
        if np.all(dist < 1e-12):
            return self._trajectory(np.zeros(1), q0[None, :], tool, np.zeros(1, dtype=int), [r], [label])
        active = dist > 1e-12
        vf = r.velocity * override
        v = float(np.min(self.lim.velocity[active] * vf / dist[active]))
        a = float(np.min(self.lim.acceleration[active] * r.acceleration / dist[active]))
        jk = float(np.min(self.lim.jerk[active] * r.acceleration / dist[active]))
        if t1:
            lam = np.linspace(0.0, 1.0, 65)
            p = self.robot.fk(q0 + lam[:, None] * dq, tool)[:, :3, 3]
            dp = np.max(np.linalg.norm(np.diff(p, axis=0), axis=1)) * 64.0
            if dp > 0:
                v = min(v, 0.98 * T1_SPEED / dp)
        for _ in range(8):
            prof = plan_scurve(1.0, v, a, jk)
            steps = max(1, int(math.ceil(prof.duration / self.period - 1e-9)))
            if steps * self.period > prof.duration * (1 + 1e-12):
                prof = prof.stretch(steps * self.period)
            t = np.arange(steps + 1) * self.period
            lam = np.clip(prof.sample(t)[0], 0.0, 1.0)
            lam[-1] = 1.0
            q = q0 + lam[:, None] * dq
            q[-1] = q1
            traj = self._trajectory(t, q, tool, np.zeros(t.shape[0], dtype=int), [r], [label])
            over = self._excess(traj, T1_SPEED if t1 else None)
            if over <= 1.0:
                return traj
            f = over * 1.02
            v, a, jk = v / f, a / f ** 2, jk / f ** 3
        return traj

    def _joint_target(self, r: MoveJ, q0: np.ndarray, tool: np.ndarray, label: str,
                      following: list) -> np.ndarray:
        tgt = r.target
        if isinstance(tgt, JointTarget):
            q1 = np.asarray(tgt.q, dtype=float)
            if not self.lim.within(q1, tol=1e-9):
                j = int(np.argmax((q1 < self.lim.lower - 1e-9) | (q1 > self.lim.upper + 1e-9)))
                raise PlanningError(
                    f"target {tgt.name or ''} puts joint {j + 1} at {math.degrees(q1[j]):.3f} deg, "
                    f"outside [{math.degrees(self.lim.lower[j]):g}, "
                    f"{math.degrees(self.lim.upper[j]):g}] deg", reason="joint_limit",
                    move=label, source=r.source, joint=j + 1, fraction=1.0)
            return q1
        T = np.asarray(tgt.pose, dtype=float)
        near = q0 if tgt.q_hint is None else np.asarray(tgt.q_hint, dtype=float)
        cands = self.robot.ik_candidates(T, tool, q_ref=near)
        ok = cands.valid[0]
        if tgt.config and ok.any():
            b = _config_branch(tgt.config)
            if b is None:
                raise PlanningError(f"target {tgt.name or ''} has an unknown configuration "
                                    f"{tgt.config!r}; write three letters such as FUN",
                                    reason="invalid", move=label, source=r.source)
            ok = ok & (cands.branch == b)
            if not ok.any():
                raise PlanningError(
                    f"target {tgt.name or ''} cannot be reached in configuration {tgt.config} "
                    f"within the joint limits; teach it again or change CONF", reason="joint_limit",
                    move=label, source=r.source, position=T[:3, 3], fraction=1.0)
        valid = cands.q[0][ok]
        if valid.shape[0] == 0:
            try:
                self.robot.ik(T, near, tool=tool)
            except IKError as exc:
                raise PlanningError(f"target {tgt.name or ''} cannot be reached: {exc}",
                                    reason="unreachable" if exc.reason == "unreachable"
                                    else exc.reason, move=label, source=r.source,
                                    position=T[:3, 3], fraction=1.0, joint=exc.joint) from exc
        order = np.argsort(np.linalg.norm(valid - near, axis=1))
        valid = valid[order]
        if following:
            q1 = self._first_feasible(following, valid)
            if q1 is not None:
                return q1
        return valid[0]

    def _first_feasible(self, reqs: list, starts: np.ndarray) -> np.ndarray | None:
        """The first of ``starts`` (K, 6) (all at the same pose) from which the Cartesian group
        ``reqs`` can be followed, or None. The geometry is built once for all of them."""
        try:
            moves = self.paths.build_moves(reqs, starts[0], self._tool(reqs[0]))
            path, _ = self.paths.composite(moves)
        except PlanningError:
            return None
        s = self.paths.grid(path)
        for q0 in starts:
            try:
                self._follow(path, s, q0, moves[0].tool, moves, refine=True)
            except PlanningError:
                continue
            return q0
        return None

    # --- Cartesian groups -----------------------------------------------------------------

    def _geometry_and_track(self, reqs: list, q0: np.ndarray):
        moves = self.paths.build_moves(reqs, q0, self._tool(reqs[0]))
        path, stops = self.paths.composite(moves)
        tool = moves[0].tool
        s = self.paths.grid(path)
        q, b = self._follow(path, s, q0, tool, moves, refine=True)
        return moves, path, stops, tool, q[0], q[1], b

    def _follow(self, path: CompositePath, s: np.ndarray, q0: np.ndarray, tool: np.ndarray,
                moves: list[Move], refine: bool, branch: int | None = None,
                poses: np.ndarray | None = None):
        """Joints along s from q0 on one continuous track; refine the grid where joints jump.

        ``refine=False`` (sampling): follow ``branch`` through ``poses`` (= path.pose(s)).
        """
        if not refine:
            poses = path.pose(s) if poses is None else poses
            qb, _, _ = track_one(self.robot, poses, branch, tool, q_ref=q0)
            qb = start_near(qb, q0)
            if np.max(np.abs(qb[0] - q0)) >= 1e-5:
                m = moves[0]
                raise PlanningError("the start joints do not match the path's start pose",
                                    reason="invalid", move=m.label, source=m.request.source)
            return (qb, None), branch
        for _ in range(30):          # refinement rounds: each halves the flagged intervals
            poses = path.pose(s)
            tr = track(self.robot, poses, tool, q_ref=q0)
            cands = []
            for b in (range(8) if branch is None else [branch]):
                qb = tr.shifted_to(b, q0)
                if np.max(np.abs(qb[0] - q0)) < 1e-5:
                    cands.append((b, qb))
            if not cands:
                m = moves[0]
                raise PlanningError("the start joints do not match the path's start pose",
                                    reason="invalid", move=m.label, source=m.request.source)
            ds = np.diff(s)
            big = np.zeros(s.shape[0], dtype=bool)
            for b, qb in cands:
                # refine where a joint turns more than _REFINE_STEP between grid points
                step = np.max(np.abs(np.diff(qb, axis=0)), axis=1)
                big[1:] |= (step > _REFINE_STEP) & (ds > 1e-7)
            if not big.any():
                break
            idx = np.nonzero(big)[0]
            s = np.unique(np.concatenate([s, 0.5 * (s[idx] + s[idx - 1])]))
        best = None
        for b, qb in cands:
            step = np.zeros_like(qb)
            step[1:] = np.abs(np.diff(qb, axis=0))
            ds = np.concatenate([[1.0], np.diff(s)])
            rate = step / ds[:, None]
            # joint rate beyond what MIN_SPEED allows: the path cannot be followed at speed
            too_fast = (rate > self.lim.velocity / MIN_SPEED) & (step > 1e-3)
            prob = first_problem(qb, tr.reachable[:, b], np.where(too_fast, np.inf, 0.0),
                                 self.lim.lower, self.lim.upper, 1.0)
            if prob is None:
                return (qb, s), b
            if best is None or prob.index > best[0].index:
                best = (prob, b, qb)
        prob, b, qb = best
        self._raise_problem(prob, path, s, qb, moves)

    def _raise_problem(self, prob, path: CompositePath, s: np.ndarray, q: np.ndarray,
                       moves: list[Move]):
        k = prob.index
        owner = int(path.owner(s[k:k + 1])[0])
        m = moves[owner]
        pos = path.position(s[k:k + 1])[0]
        # fraction along the move
        starts = [i for i, o in enumerate(path.owners) if o == owner]
        s_a = path.starts[starts[0]]
        s_b = path.starts[starts[-1] + 1]
        frac = float((s[k] - s_a) / max(s_b - s_a, 1e-300))
        where = (f"at {frac * 100:.1f} % of the move, TCP ({pos[0] * 1e3:.2f}, {pos[1] * 1e3:.2f}, "
                 f"{pos[2] * 1e3:.2f}) mm")
        if prob.reason == "unreachable":
            msg = f"the path leaves the robot's reach {where}; keep the path within reach"
        elif prob.reason == "joint_limit":
            j = prob.joint - 1
            msg = (f"joint {prob.joint} would reach {math.degrees(prob.value):.2f} deg {where}, "
                   f"beyond its limits [{math.degrees(self.lim.lower[j]):g}, "
                   f"{math.degrees(self.lim.upper[j]):g}] deg; change the path or the "
                   f"start configuration")
        else:
            msg = (f"the path passes through a singularity {where}: joint {prob.joint} would "
                   f"have to turn almost instantly (the speed would drop below "
                   f"{MIN_SPEED * 1e3:g} mm/s); move the path away from it or use MOVJ")
        raise PlanningError(msg, reason=prob.reason, move=m.label, source=m.request.source,
                            position=pos, fraction=frac, joint=prob.joint)

    def _plan_cartesian(self, reqs: list, q0: np.ndarray, override: float, t1: bool) -> Trajectory:
        moves, path, stops, tool, q_grid, s_grid, branch = self._geometry_and_track(reqs, q0)
        if path.length < 1e-12:
            return self._trajectory(np.zeros(1), q0[None, :].copy(), tool, np.zeros(1, dtype=int),
                                    [m.request for m in moves], [m.label for m in moves])
        v_lim, a_lim, j_lim = self._grid_limits(path, s_grid, q_grid, moves, override, t1)
        # piece edges: forced at move/blend boundaries where the programmed speed changes
        piece_edges_s = path.piece_edges()
        breaks = np.searchsorted(s_grid, piece_edges_s[1:-1])
        stop_s = piece_edges_s[np.asarray(stops, dtype=int)] if stops else np.zeros(0)
        stop_idx = np.searchsorted(s_grid, stop_s)
        scale = np.ones(s_grid.shape[0])
        t1_cap = T1_SPEED if t1 else None
        for attempt in range(10):
            edges = pieces_from_limits(v_lim * scale, breaks=np.concatenate([breaks, stop_idx]))
            lo_i, hi_i = edges[:-1], edges[1:]
            vp = np.minimum.reduceat(v_lim * scale, lo_i)
            vp = np.minimum(vp, (v_lim * scale)[hi_i])
            ap = np.minimum(np.minimum.reduceat(a_lim, lo_i), a_lim[hi_i])
            jp = np.minimum(np.minimum.reduceat(j_lim, lo_i), j_lim[hi_i])
            smin = np.minimum(np.minimum.reduceat(scale, lo_i), scale[hi_i])
            ap = ap * smin ** 2
            jp = jp * smin ** 3
            stop_edges = np.nonzero(np.isin(edges, stop_idx))[0]
            timing = time_pieces(s_grid[edges], vp, ap, jp, self.period, stop_edges)
            poses = path.pose(timing.s)
            (q, _), _ = self._follow(path, timing.s, q0, tool, moves, refine=False, branch=branch,
                                     poses=poses)
            q[-1] = self._end_joints(q[-1], moves[-1])
            self._check_same_track(q, timing.s, q_grid, s_grid, path, moves)
            owner = path.owner(timing.s)
            traj = self._trajectory(timing.t, q, tool, owner, [m.request for m in moves],
                                    [m.label for m in moves], poses=poses)
            ratio = self._excess_per_sample(traj, t1_cap, jerk=True)
            if np.max(ratio) <= 1.0:
                break
            # lower the limit around offending samples (±3 samples) and re-time
            bad = np.nonzero(ratio > 1.0)[0]
            factor = np.ones(s_grid.shape[0])
            for k in bad:
                # the grid points around the sample (at least the two that bracket it)
                i0 = max(int(np.searchsorted(s_grid, timing.s[max(k - 3, 0)])) - 1, 0)
                i1 = int(np.searchsorted(s_grid, timing.s[min(k + 3, len(timing.s) - 1)])) + 1
                sel = slice(i0, min(i1 + 1, s_grid.shape[0]))
                factor[sel] = np.minimum(factor[sel], 0.98 / ratio[k])
            if attempt >= 6:                 # local slow-downs did not settle: slow it all
                factor = np.minimum(factor, 0.98 / float(np.max(ratio)))
            scale *= factor
        else:
            # lowering the speed did not help: the joints jump between samples there
            k = int(np.argmax(ratio))
            per_joint = np.maximum(np.abs(traj.qd[k]) / self.lim.velocity,
                                   np.abs(traj.qdd[k]) / self.lim.acceleration)
            j = int(np.argmax(per_joint))
            self._raise_problem(Problem(k, "singular", j + 1, float(traj.q[k, j])), path,
                                timing.s, traj.q, moves)
        self._check_positions(traj, path, timing.s, moves)
        return traj

    def _check_same_track(self, q, s, q_grid, s_grid, path, moves) -> None:
        """The samples must follow the grid's track: where they leave it (by more than
        _TRACK_TOL) the path is so close to a singularity that the branch is undefined."""
        ref = np.stack([np.interp(s, s_grid, q_grid[:, j]) for j in range(6)], axis=1)
        dev = np.abs(q - ref)
        if np.max(dev) > _TRACK_TOL:
            k = int(np.argmax(np.max(dev, axis=1) > _TRACK_TOL))
            j = int(np.argmax(dev[k]))
            self._raise_problem(Problem(k, "singular", j + 1, float(q[k, j])), path, s, q, moves)

    def _end_joints(self, q_end: np.ndarray, m: Move) -> np.ndarray:
        """The last sample exactly: a joint target's own joints when it matches the path's end."""
        r = m.request
        tgt = r.points[-1] if isinstance(r, MoveS) else r.target
        if isinstance(tgt, JointTarget) and np.max(np.abs(np.asarray(tgt.q) - q_end)) < 1e-6:
            return np.asarray(tgt.q, dtype=float).copy()
        return q_end

    def _grid_limits(self, path, s, q, moves, override, t1):
        """Speed, path-acceleration and path-jerk limits (n,) at the grid points."""
        owner = path.owner(s)
        speeds = np.array([self._move_speed(m, override) for m in moves])
        v = speeds[owner]
        v = np.minimum(v, T1_SPEED if t1 else self.tcp_speed)
        kappa = path.curvature(s)
        with np.errstate(divide="ignore"):
            v = np.minimum(v, np.sqrt(self.tcp_acc / np.maximum(kappa, 1e-300)))
        quats = path.quaternion(s)
        dtheta = np.linalg.norm(relative_rotvec(quats[:-1], quats[1:]), axis=1)
        ds = np.maximum(np.diff(s), 1e-300)
        rate = dtheta / ds
        rate = np.maximum(np.concatenate([rate[:1], rate]), np.concatenate([rate, rate[-1:]]))
        with np.errstate(divide="ignore"):
            v = np.minimum(v, self.orientation_speed / np.maximum(rate, 1e-300))
        dq = np.gradient(q, s, axis=0, edge_order=2) if s.shape[0] > 2 else \
            np.gradient(q, s, axis=0)
        ddq = np.gradient(dq, s, axis=0)
        adq, addq = np.abs(dq) + 1e-300, np.abs(ddq) + 1e-300
        vmax, amax, jmax = self.lim.velocity, self.lim.acceleration, self.lim.jerk
        v = np.minimum(v, 0.98 * np.min(vmax / adq, axis=1))
        v = np.minimum(v, np.min(np.sqrt(0.5 * amax / addq), axis=1))
        acc = np.array([m.request.acceleration for m in moves])[owner]
        a = np.minimum(self.tcp_acc * acc, np.min(0.45 * amax / adq, axis=1) * acc)
        j = np.minimum(self.tcp_jerk * acc, np.min(0.45 * jmax / adq, axis=1) * acc)
        return np.maximum(v, MIN_SPEED * 0.5), a, j

    def _move_speed(self, m: Move, override: float) -> float:
        if m.segment is not None and m.segment.kind == "rotation":
            return self.orientation_speed * override * ROTATION_RHO
        return min(m.request.speed, self.tcp_speed) * override

    def _check_positions(self, traj: Trajectory, path, s, moves) -> None:
        q = traj.q
        bad = (q < self.lim.lower - 1e-9) | (q > self.lim.upper + 1e-9)
        if bad.any():
            k = int(np.argmax(bad.any(axis=1)))
            j = int(np.argmax(bad[k]))
            self._raise_problem(Problem(k, "joint_limit", j + 1, float(q[k, j])), path, s, q, moves)

    # --- trajectories and checks ------------------------------------------------------------

    def _trajectory(self, t, q, tool, move, reqs, labels, poses=None) -> Trajectory:
        qd, qdd, jerk = derivatives(q, self.period)
        # the commanded poses where known (the IK solves them to ~1e-12 m), else FK
        tcp = self.robot.fk(q, tool) if poses is None else poses
        return Trajectory(t=np.asarray(t, dtype=float), q=q, qd=qd, qdd=qdd, jerk=jerk, tcp=tcp,
                          move=np.asarray(move, dtype=int), sources=tuple(r.source for r in reqs),
                          labels=tuple(labels), period=self.period,
                          stops=np.array([0, len(t) - 1]))

    def _excess_per_sample(self, traj: Trajectory, tcp_cap: float | None,
                           jerk: bool = False) -> np.ndarray:
        """Per sample, the time-scale factor by which the motion exceeds its limits there.

        Slowing a motion down by f divides velocities by f, accelerations by f² and jerks by
        f³, so the factor is ``max(v/v_max, sqrt(a/a_max), cbrt(j/j_max))`` (<= 1: within).
        """
        rv = np.max(np.abs(traj.qd) / self.lim.velocity, axis=1)
        ra = np.sqrt(np.max(np.abs(traj.qdd) / self.lim.acceleration, axis=1))
        ratio = np.maximum(rv, ra)
        if jerk:
            ratio = np.maximum(ratio, np.cbrt(np.max(np.abs(traj.jerk) / self.lim.jerk, axis=1)))
        if tcp_cap is not None:
            ratio = np.maximum(ratio, traj.tcp_speed / tcp_cap)
        return ratio

    def _excess_for_overlap(self, t1: bool):
        cap = T1_SPEED if t1 else None
        # velocity and acceleration (and the T1 cap): the superposed jerks may add up
        return lambda traj, _cap=None: self._excess_per_sample(traj, cap, jerk=False)

    def _excess(self, traj: Trajectory, tcp_cap: float | None) -> float:
        return float(np.max(self._excess_per_sample(traj, tcp_cap, jerk=True)))


def _same_tool(a, b) -> bool:
    if a is None and b is None:
        return True
    if a is None or b is None:
        return False
    return bool(np.allclose(a, b))


def _config_branch(code: str) -> int | None:
    """Branch index ``4 shoulder + 2 elbow + wrist`` of a CONF code such as ``"FUN"``."""
    code = code.strip().upper()
    if len(code) != 3 or code[0] not in "FB" or code[1] not in "UD" or code[2] not in "NF":
        return None
    return 4 * (code[0] == "B") + 2 * (code[1] == "D") + (code[2] == "F")

