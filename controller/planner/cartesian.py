"""One Cartesian group (MOVL, MOVC, MOVS joined by zones): geometry, IK track, timing, samples.

docs/robot.md errata 2, 3 and 5:

1. geometry: lines, arcs, NURBS (through the points or on them as control vertices) with their
   orientation (Slerp / rotation-vector NURBS), trimmed at the zones and joined by blends
   (:class:`~controller.planner.paths.PathBuilder`);
2. IK along a grid of the path (about every ``grid_step``), refined where joints move fast: one
   continuous track from the current joints; unreachable, limit and singularity problems are
   raised here, before any motion, with the move, the place and the joint;
3. speed limits along the grid and one chain of S-curves (:mod:`controller.planner.timing`);
4. sampling at the period, IK per sample, derivatives, and a check of every sample against the
   joint velocity/acceleration/jerk limits, the TCP cap and the joints' peak torques with each
   move's payload (:mod:`controller.planner.torque`); where a sample exceeds, that stretch's
   speed is lowered and the group re-timed. A stretch where no speed keeps a joint within its
   peak torque (gravity alone exceeds it) is refused.
"""

from __future__ import annotations

from dataclasses import replace
from typing import NoReturn

import numpy as np

from controller.errors import PlanningError
from controller.motion.rows import row_max, row_min, row_norm
from controller.planner.checks import MIN_SPEED, T1_SPEED, SampleChecks
from controller.planner.follow import Problem, first_problem, start_near, track, track_one
from controller.planner.geometry import CompositePath, relative_rotvec
from controller.planner.paths import ROTATION_RHO, Move, PathBuilder, tool_of
from controller.planner.problems import (check_positions, check_same_track, place_on_path,
                                         raise_problem)
from controller.planner.requests import JointTarget, MoveS
from controller.planner.timing import pieces_from_limits, time_pieces
from controller.planner.torque import TorqueSlowdown, torque_error
from controller.planner.trajectory import Trajectory
from controller.robot import RobotModel

_REFINE_STEP = 0.03  # [rad] a larger joint step between grid points is looked at more closely
_ATTEMPTS = 10       # re-timings of one group (velocity, acceleration, jerk, TCP cap, torque)


class CartesianGroups:
    """Plans Cartesian groups for one robot (see the module docstring for the steps)."""

    def __init__(self, robot: RobotModel, paths: PathBuilder, checks: SampleChecks):
        self.robot = robot
        self.paths = paths
        self.checks = checks
        self.lim = robot.limits
        d = robot.description
        self.tcp_speed = d.max_tcp_speed
        self.tcp_acc = d.max_tcp_acceleration
        self.tcp_jerk = d.max_tcp_jerk
        self.orientation_speed = d.max_orientation_speed

    def first_feasible(self, reqs: list, starts: np.ndarray) -> np.ndarray | None:
        """The first of ``starts`` (K, 6) (all at the same pose) from which the group ``reqs``
        can be followed, or None. The geometry is built once for all of them."""
        try:
            moves = self.paths.build_moves(reqs, starts[0], tool_of(self.robot, reqs[0]))
            path, _ = self.paths.composite(moves)
        except PlanningError:
            return None
        s = self.paths.grid(path)
        for q0 in starts:
            try:
                self.follow(path, s, q0, moves[0].tool, moves, refine=True)
            except PlanningError:
                continue
            return q0
        return None

    def plan(self, reqs: list, q0: np.ndarray, override: float, t1: bool) -> Trajectory:
        """The group ``reqs`` from joints q0 (6,), from rest to rest."""
        moves = self.paths.build_moves(reqs, q0, tool_of(self.robot, reqs[0]))
        path, stops = self.paths.composite(moves)
        tool = moves[0].tool
        (q_grid, s_grid), branch = self.follow(path, self.paths.grid(path), q0, tool, moves,
                                               refine=True)
        if path.length < 1e-12:
            return self.checks.standstill(q0, tool, [m.request for m in moves],
                                          [m.label for m in moves])
        v_lim, a_lim, j_lim = self._grid_limits(path, s_grid, q_grid, moves, override, t1)
        # piece edges: forced at move/blend boundaries where the programmed speed changes
        piece_edges_s = path.piece_edges()
        breaks = np.searchsorted(s_grid, piece_edges_s[1:-1])
        stop_s = piece_edges_s[np.asarray(stops, dtype=int)] if stops else np.zeros(0)
        stop_idx = np.searchsorted(s_grid, stop_s)
        scale = np.ones(s_grid.shape[0])
        tscale = np.ones(s_grid.shape[0])     # the part of scale the torques asked for
        first: dict[int, tuple[int, float]] = {}   # move -> (joint, share) of its worst excess
        payloads = [m.request.payload for m in moves]
        t1_cap = T1_SPEED if t1 else None
        for attempt in range(_ATTEMPTS):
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
            timing = time_pieces(s_grid[edges], vp, ap, jp, self.checks.period, stop_edges)
            poses = path.pose(timing.s)
            (q, _), _ = self.follow(path, timing.s, q0, tool, moves, refine=False, branch=branch,
                                    poses=poses)
            q[-1] = _end_joints(q[-1], moves[-1])
            check_same_track(q, timing.s, q_grid, s_grid, path, moves, self.lim)
            owner = path.owner(timing.s)
            traj = self.checks.trajectory(timing.t, q, tool, owner, [m.request for m in moves],
                                          [m.label for m in moves], poses=poses)
            kinematic = self.checks.excess_per_sample(traj, t1_cap, jerk=True)
            ratio = kinematic
            torque = None
            if np.max(kinematic) <= 1.0:        # within the kinematic limits: now the torques
                torque = self.checks.torque.excess_of(traj, payloads)
                if torque.infeasible.any():
                    self._raise_torque(torque, int(np.argmax(torque.infeasible)), path,
                                       timing.s, moves)
                ratio = torque.factor
            if np.max(ratio) <= 1.0:
                break
            # lower the limit around offending samples (±3 samples) and re-time
            bad = np.nonzero(ratio > 1.0)[0]
            factor = np.ones(s_grid.shape[0])
            tfactor = np.ones(s_grid.shape[0])
            for k in bad:
                # the grid points around the sample (at least the two that bracket it)
                i0 = max(int(np.searchsorted(s_grid, timing.s[max(k - 3, 0)])) - 1, 0)
                i1 = int(np.searchsorted(s_grid, timing.s[min(k + 3, len(timing.s) - 1)])) + 1
                sel = slice(i0, min(i1 + 1, s_grid.shape[0]))
                factor[sel] = np.minimum(factor[sel], 0.98 / ratio[k])
                if torque is not None:
                    tfactor[sel] = np.minimum(tfactor[sel], 0.98 / ratio[k])
            if torque is not None:
                for m in np.unique(traj.move[bad]):
                    worst = bad[traj.move[bad] == m]
                    j = int(torque.joint[worst[np.argmax(ratio[worst])]])
                    share = float(np.max(torque.share[traj.move == m, j]))
                    if share > first.get(int(m), (0, 0.0))[1]:
                        first[int(m)] = (j, share)
            if attempt >= 6:                 # local slow-downs did not settle: slow it all
                factor = np.minimum(factor, 0.98 / float(np.max(ratio)))
                if torque is not None:
                    tfactor = np.minimum(tfactor, factor)
            scale *= factor
            tscale *= tfactor
        else:
            if torque is not None:
                self._raise_torque(torque, int(np.argmax(torque.factor)), path, timing.s, moves,
                                   _ATTEMPTS)
            # lowering the speed did not help: the joints jump between samples there
            k = int(np.argmax(ratio))
            per_joint = np.maximum(np.abs(traj.qd[k]) / self.lim.velocity,
                                   np.abs(traj.qdd[k]) / self.lim.acceleration)
            j = int(np.argmax(per_joint))
            raise_problem(Problem(k, "singular", j + 1, float(traj.q[k, j])), path, timing.s,
                          moves, self.lim)
        check_positions(traj.q, path, timing.s, moves, self.lim)
        if first:
            grid_owner = path.owner(s_grid)
            traj = replace(traj, slowed=tuple(
                TorqueSlowdown(m, float(np.min(tscale[grid_owner == m], initial=1.0)), *first[m])
                for m in sorted(first)))
        return traj

    def _raise_torque(self, torque, k: int, path: CompositePath, s: np.ndarray,
                      moves: list[Move], attempts: int | None = None) -> NoReturn:
        """The torque error of sample ``k`` at arc length s[k], with the move and the place."""
        m, pos, frac, where = place_on_path(path, s, k, moves)
        raise torque_error(torque, k, m.label, m.request.source, self.robot, where, pos, frac,
                           attempts)

    def follow(self, path: CompositePath, s: np.ndarray, q0: np.ndarray, tool: np.ndarray,
               moves: list[Move], refine: bool, branch: int | None = None,
               poses: np.ndarray | None = None):
        """Joints along s from q0 on one continuous track; refine the grid where joints jump.

        Returns ``((q (N, 6), s (N,)), branch)``. ``refine=False`` (sampling): follow
        ``branch`` through ``poses`` (= path.pose(s)); the returned s is then None.
        """
        if not refine:
            poses = path.pose(s) if poses is None else poses
            qb, _, _ = track_one(self.robot, poses, branch, tool, q_ref=q0)
            qb = start_near(qb, q0)
            if np.max(np.abs(qb[0] - q0)) >= 1e-5:
                _refuse_start(moves)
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
                _refuse_start(moves)
            ds = np.diff(s)
            big = np.zeros(s.shape[0], dtype=bool)
            for b, qb in cands:
                # refine where a joint turns more than _REFINE_STEP between grid points
                step = row_max(np.abs(np.diff(qb, axis=0)))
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
        raise_problem(best[0], path, s, moves, self.lim)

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
        dtheta = row_norm(relative_rotvec(quats[:-1], quats[1:]))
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
        v = np.minimum(v, 0.98 * row_min(vmax / adq))
        v = np.minimum(v, row_min(np.sqrt(0.5 * amax / addq)))
        acc = np.array([m.request.acceleration for m in moves])[owner]
        a = np.minimum(self.tcp_acc * acc, row_min(0.45 * amax / adq) * acc)
        j = np.minimum(self.tcp_jerk * acc, row_min(0.45 * jmax / adq) * acc)
        return np.maximum(v, MIN_SPEED * 0.5), a, j

    def _move_speed(self, m: Move, override: float) -> float:
        if m.segment is not None and m.segment.kind == "rotation":
            return self.orientation_speed * override * ROTATION_RHO
        return min(m.request.speed, self.tcp_speed) * override


def _refuse_start(moves: list[Move]) -> NoReturn:
    m = moves[0]
    raise PlanningError("the start joints do not match the path's start pose",
                        reason="invalid", move=m.label, source=m.request.source)


def _end_joints(q_end: np.ndarray, m: Move) -> np.ndarray:
    """The last sample exactly: a joint target's own joints when it matches the path's end."""
    r = m.request
    tgt = r.points[-1] if isinstance(r, MoveS) else r.target
    if isinstance(tgt, JointTarget) and np.max(np.abs(np.asarray(tgt.q) - q_end)) < 1e-6:
        return np.asarray(tgt.q, dtype=float).copy()
    return q_end
