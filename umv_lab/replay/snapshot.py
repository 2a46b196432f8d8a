"""A still image of a recorded episode with matplotlib (for docs and headless machines without a rerun viewer).

Top: the robot's geometry in 3D at a few instants, each panel centred on the robot, with its path on the
ground. Bottom: commands vs measured values, joint positions vs setpoints, and contact forces (wheels, frame,
head), with the instants marked.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from umv_lab.replay.episode import Episode, _quat_apply
from umv_lab.replay.rerun_writer import BODY_COLORS

_BOX_QUADS = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
# Triangles only: matplotlib pads ragged polygon lists with uninitialised memory and autoscales over it
# (matplotlib 3.11 ``Poly3DCollection._get_vector``), which made a snapshot fail at random with
# "Axis limits cannot be NaN or Inf".
_BOX_FACES = [tri for a, b, c, d in _BOX_QUADS for tri in ((a, b, c), (a, c, d))]
_SIGNS = np.array(list(itertools.product((-1, 1), repeat=3)), dtype=np.float64)


def _body_polygons(ep: Episode, slot: int, t: int) -> list[tuple[str, np.ndarray]]:
    """World-frame polygons ``(body name, (P, 3))`` of every geometry of env ``slot`` at step ``t``."""
    out = []
    names = ep.meta["body_names"]
    for g in range(len(ep["geom_body"])):
        b = int(ep["geom_body"][g])
        pos, quat = ep["body_pos"][t, slot, b].astype(np.float64), ep["body_quat"][t, slot, b].astype(np.float64)
        if str(ep["geom_kind"][g]) == "box":
            local = _quat_apply(ep["geom_quat"][g], _SIGNS * ep["geom_half"][g]) + ep["geom_pos"][g]
            world = _quat_apply(quat, local) + pos
            out += [(names[b], world[list(f)]) for f in _BOX_FACES]
        else:
            v0, nv = ep["geom_vertex_span"][g]
            f0, nf = ep["geom_face_span"][g]
            world = _quat_apply(quat, ep["mesh_vertices"][v0 : v0 + nv].astype(np.float64)) + pos
            faces = ep["mesh_faces"][f0 : f0 + nf]
            out += [(names[b], world[f]) for f in faces]
    return out


def _instants(ep: Episode, slot: int, count: int) -> list[int]:
    """``count`` steps spread over the env's first episode (or the whole recording)."""
    ends = np.flatnonzero(ep["done"][:, slot])
    last = int(ends[0]) - 1 if len(ends) and ends[0] > count else ep.num_steps - 1
    return sorted(set(np.rint(np.linspace(0, last, count)).astype(int).tolist()))


def _draw_robot(ax: object, ep: Episode, slot: int, step: int, path: np.ndarray, root: int) -> None:
    """One 3D panel: the robot at ``step`` in a 1.4 m box around its bike frame, with its path on the ground."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    polys = _body_polygons(ep, slot, step)
    colors = [np.array(BODY_COLORS.get(name, (180, 180, 180))) / 255.0 for name, _ in polys]
    triangles = np.stack([p for _, p in polys])  # (P, 3, 3): one regular array, nothing padded
    ax.add_collection3d(Poly3DCollection(triangles, facecolors=colors, edgecolors="none"))
    centre = path[step]
    half = 0.55
    ax.plot(path[:, 0], path[:, 1], np.zeros(len(path)), color="tab:blue", lw=0.8)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(0.0, 2 * half)
    ax.set_box_aspect((1, 1, 1))
    x, y, z, w = ep["body_quat"][step, slot, root].astype(np.float64)
    heading = np.degrees(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
    ax.view_init(elev=15, azim=heading - 65.0)  # from the robot's left, slightly ahead
    ax.set_title(f"t = {ep.time[step]:.2f} s", fontsize=10)
    ax.tick_params(labelsize=6)


def render_snapshot(episode: Episode, path: str | Path, env_id: int | None = None, instants: int = 4) -> Path:
    """Save a PNG of recorded env ``env_id`` (default: the first recorded) at ``instants`` instants."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ep = episode
    ids = [int(e) for e in ep.meta["env_ids"]]
    slot = ids.index(env_id) if env_id is not None else 0
    steps = _instants(ep, slot, instants)
    t = ep.time
    names = ep.meta["body_names"]
    root = names.index("bike") if "bike" in names else 0
    root_path = ep["body_pos"][:, slot, root].astype(np.float64)
    fig = plt.figure(figsize=(4.0 * len(steps), 8.5), dpi=100)
    grid = fig.add_gridspec(2, 3 * len(steps), height_ratios=[1.15, 1.0], hspace=0.25, wspace=0.9)
    for k, step in enumerate(steps):
        _draw_robot(fig.add_subplot(grid[0, 3 * k : 3 * k + 3], projection="3d"), ep, slot, step, root_path, root)
    width = 3 * len(steps) // 3
    ax = [fig.add_subplot(grid[1, i * width : (i + 1) * width]) for i in range(3)]
    for cmd in ep.meta["commands"]:
        values, measured = ep[f"command.{cmd['name']}"][:, slot], ep.arrays.get(f"measured.{cmd['name']}")
        for i, comp in enumerate(cmd["layout"]):
            line = ax[0].plot(t, values[:, i], ls="--", lw=1.2, label=f"{comp} command")[0]
            if measured is not None:
                ax[0].plot(t, measured[:, slot, i], color=line.get_color(), lw=1.0, label=f"{comp} measured")
    ax[0].set_title("commands vs measured")
    for j, (joint, kind) in enumerate(zip(ep.meta["joint_names"], ep.meta["setpoint_kind"])):
        if kind != "position":
            continue
        line = ax[1].plot(t, ep["joint_pos"][:, slot, j], lw=1.0, label=joint)[0]
        ax[1].plot(t, ep["setpoints"][:, slot, j], ls="--", color=line.get_color(), lw=1.0, label=f"{joint} setpoint")
    ax[1].set_title("joint positions and setpoints [rad]")
    for c, body in enumerate(ep.meta["contact_bodies"]):
        ax[2].plot(t, ep["contact_force"][:, slot, c], lw=1.0, label=body)
    ax[2].set_title("contact forces [N] (peak per policy step)")
    for a in ax:
        for step in steps:
            a.axvline(t[step], color="0.6", lw=0.6)
        for end in np.flatnonzero(ep["done"][:, slot]):
            a.axvline(t[end], color="tab:red", lw=0.8, ls=":")
        a.set_xlabel("time [s]")
        a.legend(fontsize=7, ncol=2, loc="best")
        a.grid(alpha=0.3)
    task = ep.meta.get("task") or "episode"
    fig.suptitle(f"{task}: recorded env {ids[slot]} (grey lines: the instants above; red dotted: episode ends)")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path
