"""Trajectory: joint motion sampled at the interpolation period, and its export.

A :class:`Trajectory` is what the planner produces and the runtime executes: per sample the time,
joint positions and their derivatives, the TCP pose and the instruction that produced it.
Inside it is SI (s, rad, rad/s, ..., m); the files written for people (:meth:`write_txt`,
:meth:`write_csv`) are in mm and degrees, converted in :data:`_EXPORT_COLUMNS` only.

Long programs are produced in chunks (:meth:`controller.planner.Planner.iter_plan`); a
:class:`TrajectoryWriter` streams chunks to a file so that no more than one chunk is in memory.
"""

from __future__ import annotations

import io
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from controller.motion.rotations import matrix_to_rpy
from controller.motion.rows import row_norm
from controller.outputs import file_mode
from controller.planner.requests import SourceRef

_RAD2DEG = 180.0 / np.pi


@dataclass(frozen=True)
class Trajectory:
    """Joint trajectory sampled every ``period`` seconds.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times [s], ``t[k] = t[0] + k * period``.
    q, qd, qdd, jerk : ndarray, shape (N, 6)
        Joint positions [rad], velocities [rad/s], accelerations [rad/s²], jerks [rad/s³].
        The derivatives are central differences of the sampled positions (what the drives see),
        with the robot at rest before the first and after the last sample of a stop.
    tcp : ndarray, shape (N, 4, 4)
        ``world2tcp`` of every sample [m].
    move : ndarray of int, shape (N,)
        Index into :attr:`sources` of the instruction each sample belongs to.
    sources : tuple of (SourceRef or None)
        One per planned instruction (in order); ``labels`` the matching short texts
        (``"MOVL P3"``).
    period : float
        Interpolation period [s].
    stops : ndarray of int
        Indices of the samples where the robot is at rest between moves (chunk ends).
    slowed : tuple of TorqueSlowdown
        The moves the planner slowed so that no joint needs more than its peak torque
        (:class:`~controller.planner.torque.TorqueSlowdown`, move indices into :attr:`sources`).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    jerk: np.ndarray
    tcp: np.ndarray
    move: np.ndarray
    sources: tuple[SourceRef | None, ...] = ()
    labels: tuple[str, ...] = ()
    period: float = 0.004
    stops: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    slowed: tuple = ()

    def __post_init__(self) -> None:
        n = self.t.shape[0]
        for name in ("q", "qd", "qdd", "jerk"):
            arr = getattr(self, name)
            if arr.shape != (n, 6):
                raise ValueError(f"Trajectory.{name} must have shape ({n}, 6), got {arr.shape}")
        if self.tcp.shape != (n, 4, 4):
            raise ValueError(f"Trajectory.tcp must have shape ({n}, 4, 4), got {self.tcp.shape}")
        if self.move.shape != (n,):
            raise ValueError(f"Trajectory.move must have shape ({n},), got {self.move.shape}")

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.t[-1] - self.t[0]) if len(self) else 0.0

    @property
    def tcp_position(self) -> np.ndarray:
        """TCP positions (N, 3) [m]."""
        return self.tcp[:, :3, 3]

    @property
    def tcp_speed(self) -> np.ndarray:
        """TCP speed (N,) [m/s], central differences of the sampled positions."""
        return row_norm(_central_difference(self.tcp_position, self.period, rest=True))

    def source_of(self, k: int) -> SourceRef | None:
        """The instruction that produced sample ``k``."""
        return self.sources[int(self.move[k])] if self.sources else None

    def label_of(self, k: int) -> str:
        """Short text of the instruction of sample ``k`` (``"MOVL P3"``)."""
        return self.labels[int(self.move[k])] if self.labels else ""

    def sample(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint position and velocity at any time(s) ``t`` [s] (cubic Hermite between samples).

        Parameters
        ----------
        t : float or ndarray, shape (M,)
            Times [s]; clamped to ``[t[0], t[-1]]`` (the robot holds the end points).

        Returns
        -------
        q, qd : ndarray, shape (6,) or (M, 6) [rad, rad/s]
        """
        scalar = np.ndim(t) == 0
        tt = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.t[0], self.t[-1])
        if len(self) == 1:
            q = np.broadcast_to(self.q[0], (tt.shape[0], 6)).copy()
            qd = np.zeros_like(q)
        else:
            h = self.period
            k = np.clip(np.floor((tt - self.t[0]) / h).astype(int), 0, len(self) - 2)
            x = ((tt - self.t[k]) / h)[:, None]
            q0, q1 = self.q[k], self.q[k + 1]
            m0, m1 = self.qd[k] * h, self.qd[k + 1] * h
            x2, x3 = x * x, x * x * x
            q = (2 * x3 - 3 * x2 + 1) * q0 + (x3 - 2 * x2 + x) * m0 + (-2 * x3 + 3 * x2) * q1 \
                + (x3 - x2) * m1
            qd = ((6 * x2 - 6 * x) * q0 + (3 * x2 - 4 * x + 1) * m0 + (-6 * x2 + 6 * x) * q1
                  + (3 * x2 - 2 * x) * m1) / h
        return (q[0], qd[0]) if scalar else (q, qd)

    # --- export -----------------------------------------------------------------------------

    def write_txt(self, path: str | Path) -> Path:
        """Write every sample, one per line, as the paper's Step 5 (.txt, whitespace separated).

        The header names the columns and their units (s, deg, mm); the last column is the
        program line of the instruction. Written atomically (temp file, fsync, rename).
        """
        with TrajectoryWriter(path, "txt") as writer:
            writer.write(self)
        return Path(path)

    def write_csv(self, path: str | Path) -> Path:
        """Write every sample as CSV with velocities, accelerations and jerks (deg based units)."""
        with TrajectoryWriter(path, "csv") as writer:
            writer.write(self)
        return Path(path)


def _central_difference(x: np.ndarray, h: float, rest: bool) -> np.ndarray:
    """d/dt of samples x (N, ...) with step h; ``rest`` pads with the end samples (robot still)."""
    if x.shape[0] < 2:
        return np.zeros_like(x)
    if rest:
        padded = np.concatenate([x[:1], x, x[-1:]], axis=0)
        return (padded[2:] - padded[:-2]) / (2.0 * h)
    return np.gradient(x, h, axis=0)


def derivatives(q: np.ndarray, period: float, before: np.ndarray | None = None,
                after: np.ndarray | None = None):
    """Velocities, accelerations and jerks of sampled joints by central differences.

    Parameters
    ----------
    q : ndarray, shape (N, 6)
        Joint samples [rad] every ``period`` [s].
    before, after : ndarray, shape (M, 6), optional
        Samples just before the first and just after the last (e.g. from the neighbouring
        chunk); by default the robot is at rest there (the end samples repeated).

    Returns
    -------
    qd, qdd, jerk : ndarray, shape (N, 6)
    """
    pad = 3
    head = np.repeat(q[:1], pad, axis=0) if before is None else _pad_rows(before, q[0], pad, True)
    tail = np.repeat(q[-1:], pad, axis=0) if after is None else _pad_rows(after, q[-1], pad, False)
    x = np.concatenate([head, q, tail], axis=0)
    h = period
    v = (x[2:] - x[:-2]) / (2 * h)                      # rows 1 .. n+2p-2
    a = (x[2:] - 2 * x[1:-1] + x[:-2]) / (h * h)
    j = (x[4:] - 2 * x[3:-1] + 2 * x[1:-3] - x[:-4]) / (2 * h ** 3)   # rows 2 .. n+2p-3
    n = q.shape[0]
    return v[pad - 1:pad - 1 + n], a[pad - 1:pad - 1 + n], j[pad - 2:pad - 2 + n]


def _pad_rows(rows: np.ndarray, edge: np.ndarray, pad: int, before: bool) -> np.ndarray:
    rows = np.asarray(rows, dtype=float).reshape(-1, 6)
    if rows.shape[0] >= pad:
        return rows[-pad:] if before else rows[:pad]
    fill = np.repeat((rows[:1] if before else rows[-1:]), pad - rows.shape[0], axis=0)
    return np.concatenate([fill, rows]) if before else np.concatenate([rows, fill])


def concatenate(parts: Sequence[Trajectory]) -> Trajectory:
    """Join chunks planned one after the other into one trajectory (times made continuous).

    Each part's first sample repeats the previous part's last (the same rest position); that
    duplicate is dropped. A part that is only that sample (a move to where the robot already
    is) adds no sample; its sources and labels are kept.
    """
    parts = [p for p in parts if len(p)]
    if not parts:
        raise ValueError("concatenate needs at least one non-empty trajectory")
    period = parts[0].period
    sources: list = []
    labels: list = []
    pieces = []
    stops = []
    slowed: list = []
    t0 = parts[0].t[0]
    offset = 0
    last_q = None                   # the last sample kept so far
    for p in parts:
        skip = 1 if last_q is not None and np.allclose(p.q[0], last_q, atol=1e-12, rtol=0) \
            else 0
        n = len(p) - skip
        sl = slice(skip, None)
        t = t0 + (np.arange(n) + offset) * period
        last_q = p.q[-1]
        pieces.append({"t": t, "q": p.q[sl], "qd": p.qd[sl], "qdd": p.qdd[sl], "jerk": p.jerk[sl],
                       "tcp": p.tcp[sl], "move": p.move[sl] + len(sources)})
        stops.extend(int(s) - skip + offset for s in p.stops if int(s) - skip >= 0)
        offset += n
        slowed.extend(d.shifted(len(sources)) for d in p.slowed)
        sources.extend(p.sources)
        labels.extend(p.labels)
    cat = {k: pieces[0][k] if len(pieces) == 1 else np.concatenate([pc[k] for pc in pieces])
           for k in pieces[0]}                     # one part: its arrays as they are
    return Trajectory(**cat, sources=tuple(sources), labels=tuple(labels), period=period,
                      stops=np.asarray(stops, dtype=int), slowed=tuple(slowed))


# --- files ----------------------------------------------------------------------------------

_TXT_HEADER = ("t[s]", "q1[deg]", "q2[deg]", "q3[deg]", "q4[deg]", "q5[deg]", "q6[deg]",
               "x[mm]", "y[mm]", "z[mm]", "rx[deg]", "ry[deg]", "rz[deg]", "line")
_CSV_HEADER = (("t_s",) + tuple(f"q{i}_deg" for i in range(1, 7))
               + tuple(f"qd{i}_deg_s" for i in range(1, 7))
               + tuple(f"qdd{i}_deg_s2" for i in range(1, 7))
               + tuple(f"jerk{i}_deg_s3" for i in range(1, 7))
               + ("x_mm", "y_mm", "z_mm", "rx_deg", "ry_deg", "rz_deg", "line", "instruction"))


def _export_columns(traj: Trajectory, full: bool) -> np.ndarray:
    """The one place where trajectory units become the file's units (mm, deg)."""
    pose = np.concatenate([traj.tcp[:, :3, 3] * 1e3, matrix_to_rpy(traj.tcp[:, :3, :3]) * _RAD2DEG],
                          axis=1)
    cols = [traj.t[:, None], traj.q * _RAD2DEG]
    if full:
        cols += [traj.qd * _RAD2DEG, traj.qdd * _RAD2DEG, traj.jerk * _RAD2DEG]
    cols.append(pose)
    return np.concatenate(cols, axis=1)


class TrajectoryWriter:
    """Stream trajectory chunks to a .txt (paper's Step 5) or .csv file, written atomically.

    Use as a context manager; :meth:`write` appends one chunk; the file appears under its name
    only when the writer closes without an error (temp file, fsync, rename).
    """

    def __init__(self, path: str | Path, kind: str = "txt"):
        if kind not in ("txt", "csv"):
            raise ValueError(f"kind must be 'txt' or 'csv', got {kind!r}")
        self.path = Path(path)
        self.kind = kind
        self.samples = 0
        self._fh: io.TextIOWrapper | None = None
        self._tmp: str | None = None
        self._closed = False

    def __enter__(self) -> "TrajectoryWriter":
        self._open()
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.shutdown()

    def _open(self) -> None:
        if self._fh is not None:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, self._tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", dir=self.path.parent)
        os.fchmod(fd, file_mode())   # mkstemp makes 0600; the user's umask decides
        self._fh = os.fdopen(fd, "w", encoding="utf-8", newline="")
        if self.kind == "txt":
            self._fh.write("# trajectory: one interpolation sample per line (seed paper, Step 5)\n")
            self._fh.write("# units: time s, joints deg, TCP position mm, orientation deg (RPY Z-Y-X);"
                           " line = program line of the instruction (0 if none)\n")
            self._fh.write("# " + " ".join(_TXT_HEADER) + "\n")
        else:
            self._fh.write(",".join(_CSV_HEADER) + "\n")

    def write(self, traj: Trajectory, skip_first: bool = False) -> None:
        """Append the samples of one chunk (``skip_first`` drops a sample repeated from the last)."""
        self._open()
        assert self._fh is not None
        data = _export_columns(traj, full=self.kind == "csv")
        lines = np.array([(s.line if s is not None else 0) for s in traj.sources] or [0])[traj.move]
        start = 1 if skip_first else 0
        if self.kind == "txt":
            fmt = "%.4f " + " ".join(["%.6f"] * 6 + ["%.4f"] * 6)
            buf = io.StringIO()
            np.savetxt(buf, data[start:], fmt=fmt)
            rows = buf.getvalue().splitlines()
            self._fh.writelines(f"{r} {ln}\n" for r, ln in zip(rows, lines[start:]))
        else:
            labels = np.array([lbl.replace(",", ";") for lbl in traj.labels] or [""])[traj.move]
            buf = io.StringIO()
            np.savetxt(buf, data[start:], fmt="%.9g", delimiter=",")
            rows = buf.getvalue().splitlines()
            self._fh.writelines(f"{r},{ln},{lb}\n" for r, ln, lb in
                                zip(rows, lines[start:], labels[start:]))
        self.samples += len(traj) - start

    def write_all(self, chunks: Iterable[Trajectory]) -> int:
        """Write every chunk (dropping the repeated first sample of each after the first)."""
        first = True
        for chunk in chunks:
            self.write(chunk, skip_first=not first)
            first = False
        return self.samples

    def close(self) -> None:
        """Flush, fsync and move the file into place (idempotent)."""
        if self._closed:
            return
        self._open()
        assert self._fh is not None and self._tmp is not None
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self._fh.close()
        os.replace(self._tmp, self.path)
        self._closed = True

    def shutdown(self) -> None:
        """Abandon the file: remove the temporary, keep any earlier file (idempotent)."""
        if self._closed:
            return
        if self._fh is not None:
            self._fh.close()
        if self._tmp and os.path.exists(self._tmp):
            os.unlink(self._tmp)
        self._closed = True
