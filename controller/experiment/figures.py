"""PNG figures of the lemniscate experiment, like the seed paper's Figures 11-13 (matplotlib, Agg).

Units at this edge: mm, deg, s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from controller.planner.trajectory import Trajectory

_DEG = 180.0 / np.pi
_COLORS = {"nurbs": "tab:blue", "spline9": "tab:green", "quintic": "tab:red"}
_TITLES = {"nurbs": "NURBS, 316 vertices (paper's method)",
           "spline9": "continuous spline, 9 taught points",
           "quintic": "quintic per segment, 9 taught points"}


def write_figures(trajs: dict[str, Trajectory], out: Path) -> list[Path]:
    """Write fig11_paths.png, fig12_joints.png, fig13_curvature.png, fig_speed.png into ``out``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from controller.experiment.lemniscate import lemniscate_yz, path_curvature, taught_points

    out = Path(out)
    files = []
    true = lemniscate_yz(np.linspace(0, 2 * np.pi, 2000)) * 1e3
    pts = taught_points()[:, :3, 3] * 1e3

    # Figure 11: the paths side by side (y-z plane at x = 420 mm)
    names = [n for n in ("nurbs", "spline9", "quintic") if n in trajs]
    fig, axes = plt.subplots(1, len(names), figsize=(5.2 * len(names), 3.5), sharey=True)
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, names):
        p = trajs[name].tcp_position * 1e3
        ax.plot(true[:, 1], true[:, 2], color="0.6", lw=3.0, label="true lemniscate")
        ax.plot(p[:, 1], p[:, 2], color=_COLORS[name], lw=1.2, label="planned TCP path")
        if name != "nurbs":
            ax.plot(pts[:, 1], pts[:, 2], "ko", ms=4, label="taught points P1-P9")
        ax.set_title(_TITLES[name], fontsize=10)
        ax.set_xlabel("y [mm]")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("z [mm]")
    from matplotlib.lines import Line2D
    proxies = [Line2D([], [], color="0.6", lw=3.0), Line2D([], [], color="k", lw=1.2),
               Line2D([], [], color="k", marker="o", ls="", ms=4)]
    fig.legend(proxies, ["true lemniscate", "planned TCP path (colour per method)",
                         "taught points P1-P9"], loc="lower center", ncol=3, fontsize=9)
    fig.suptitle("Figure 11: planned paths in the plane x = 420 mm")
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    files.append(_save(fig, out / "fig11_paths.png"))
    plt.close(fig)

    # Figure 12: joint angle / velocity / acceleration under NURBS planning
    tr = trajs["nurbs"]
    t = tr.t - tr.t[0]
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for j in range(6):
        axes[0].plot(t, tr.q[:, j] * _DEG, label=f"J{j + 1}")
        axes[1].plot(t, tr.qd[:, j] * _DEG, label=f"J{j + 1}")
        axes[2].plot(t, tr.qdd[:, j] * _DEG, label=f"J{j + 1}")
    for ax, lab in zip(axes, ("angle [deg]", "velocity [deg/s]", "acceleration [deg/s²]")):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=6, fontsize=8, loc="upper center")
    axes[2].set_xlabel("time [s]")
    fig.suptitle("Figure 12: joint motion under NURBS planning (316 vertices)")
    fig.tight_layout()
    files.append(_save(fig, out / "fig12_joints.png"))
    plt.close(fig)

    # Figure 13: curvature along each path
    fig, axes = plt.subplots(len(names), 1, figsize=(9, 2.6 * len(names)), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, names):
        s, kappa = path_curvature(trajs[name].tcp_position)
        ax.plot(s * 1e3, kappa * 1e-3, color=_COLORS[name], lw=1.0)
        ax.set_title(_TITLES[name], fontsize=10)
        ax.set_ylabel("curvature [1/mm]")
        ax.grid(alpha=0.3)
        if name == "quintic":
            ax.set_yscale("symlog", linthresh=0.01)
    axes[-1].set_xlabel("arc length along the path [mm]")
    fig.suptitle("Figure 13: curvature along the paths")
    fig.tight_layout()
    files.append(_save(fig, out / "fig13_curvature.png"))
    plt.close(fig)

    # TCP speed over time: stops are visible
    fig, ax = plt.subplots(figsize=(9, 3.6))
    for name in names:
        tr = trajs[name]
        ax.plot(tr.t - tr.t[0], tr.tcp_speed * 1e3, color=_COLORS[name], label=_TITLES[name])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("TCP speed [mm/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("TCP speed: the quintic baseline stops at every taught point")
    fig.tight_layout()
    files.append(_save(fig, out / "fig_speed.png"))
    plt.close(fig)
    return files


def _save(fig, path: Path) -> Path:
    """Save atomically (temp file, rename) so a reader never sees half a PNG."""
    tmp = path.with_name(f".{path.name}.tmp")
    fig.savefig(tmp, dpi=110, format="png")
    tmp.replace(path)
    return path
