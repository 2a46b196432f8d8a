"""The picture of a repertoire's runs (as the paper's Fig. 8(A)): top view of the world, the occupancy grid, the
waypoints, every run's path coloured by the node it was in, start (magenta) and end (cyan) markers."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

NODE_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:red", "tab:brown", "tab:pink", "tab:olive")


def _rect(ax: Any, r: Any, **style: Any) -> None:
    import matplotlib.patches as mpatches
    import matplotlib.transforms as mtransforms

    patch = mpatches.Rectangle(
        (r.center[0] - r.size[0] / 2, r.center[1] - r.size[1] / 2), r.size[0], r.size[1], **style
    )
    patch.set_transform(mtransforms.Affine2D().rotate_around(r.center[0], r.center[1], r.yaw) + ax.transData)
    ax.add_patch(patch)


def top_view(rep: Any, trace: Any, node_names: list[str], out: str | Path, grid: Any = None, title: str = "") -> Path:
    """Write the picture of ``trace`` (a :class:`~umv_lab.orchestrator.recording.Trace`) to ``out`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pos, node, running = trace.arrays()
    fig, ax = plt.subplots(figsize=(7.5, 7.0), dpi=120)
    if grid is not None:
        ext = [
            grid.origin[0],
            grid.origin[0] + grid.shape[0] * grid.resolution,
            grid.origin[1],
            grid.origin[1] + grid.shape[1] * grid.resolution,
        ]
        ax.imshow(grid.occupied.T, origin="lower", extent=ext, cmap="Greys", alpha=0.25, interpolation="nearest")
    for b in rep.world.boxes:
        _rect(ax, b, facecolor="#b49a78", edgecolor="k", lw=0.8, alpha=0.9, zorder=2)
        ax.text(*b.center, f"{b.name}\n{b.height:.2f} m", ha="center", va="center", fontsize=7, zorder=3)
    for r in rep.world.regions:
        _rect(ax, r, facecolor="#fbb040", edgecolor="#c07000", lw=1.0, alpha=0.5, zorder=2)
        ax.text(*r.center, r.name, ha="center", va="center", fontsize=7, zorder=3)
    for pts in rep.world.waypoints.values():
        ax.plot(pts[:, 0], pts[:, 1], ":", color="0.4", lw=0.8, zorder=3)
        for k, p in enumerate(pts):
            ax.scatter(*p, s=140, facecolor="white", edgecolor="k", zorder=4)
            ax.text(*p, str(k + 1), ha="center", va="center", fontsize=7, zorder=5)
    for e in range(pos.shape[1]):
        live = running[:, e]
        last = int(np.flatnonzero(live)[-1]) + 1 if live.any() else 1
        xy, nd = pos[: last + 1, e, :2], node[: last + 1, e]
        for k in range(len(node_names)):
            seg = np.where(np.r_[nd[1:] == k, False] | (nd == k), 1.0, np.nan)
            ax.plot(xy[:, 0] * seg, xy[:, 1] * seg, color=NODE_COLORS[k % len(NODE_COLORS)], lw=1.2, zorder=6)
        ax.scatter(*xy[0], marker="o", s=22, color="magenta", zorder=7)
        ax.scatter(*xy[-1], marker="s", s=22, color="cyan", edgecolor="k", lw=0.5, zorder=7)
    for k, name in enumerate(node_names):
        ax.plot([], [], color=NODE_COLORS[k % len(NODE_COLORS)], lw=2, label=name)
    ax.scatter([], [], marker="o", color="magenta", label="start")
    ax.scatter([], [], marker="s", color="cyan", edgecolor="k", label="end")
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title or rep.title, fontsize=9)
    (x0, x1), (y0, y1) = rep.world.grid.bounds
    lo, hi = pos[..., :2].reshape(-1, 2).min(0), pos[..., :2].reshape(-1, 2).max(0)
    ax.set_xlim(min(x0, lo[0] - 0.5), max(x1, hi[0] + 0.5))
    ax.set_ylim(min(y0, lo[1] - 0.5), max(y1, hi[1] + 0.5))
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out
