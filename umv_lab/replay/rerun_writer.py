"""Turn a recorded :class:`~umv_lab.replay.episode.Episode` into a scrubbable rerun ``.rrd`` file.

The only module that imports ``rerun`` (inside functions: the wheel is large and optional at run time).
Layout of the recording (``<E>`` is the recorded env's index in the batch):

- ``/env_<E>`` static offset along y so that the recorded robots stand side by side (all simulated
  worlds share one origin);
- ``/env_<E>/robot/<body>`` a Transform3D per body on the timeline ``time`` (seconds), with the body's
  geometry logged once as static children ``/env_<E>/robot/<body>/<collision|visual>_<k>`` (Boxes3D or Mesh3D);
- ``/env_<E>/obstacles`` obstacle boxes (logged again when a reset moves them), ``/env_<E>/trail`` the path;
- ``/env_<E>/plots/...`` Scalars with SeriesLines names: ``commands/<command>/<component>/{command,measured}``,
  ``rewards/<term>`` and ``rewards/total``, ``joints/<joint>/{position|velocity,setpoint}``,
  ``torques/<joint>``, ``power/<joint>``, ``power/total`` (mechanical), ``power/electrical``,
  ``power/bus_voltage``, ``contacts/<body>``, ``episode/done``.
"""

from __future__ import annotations

import uuid
from pathlib import Path
from typing import Any

import numpy as np

from umv_lab.replay.episode import Episode

TIMELINE = "time"
ENV_SPACING = 2.0  # m between recorded robots in the 3D view
BODY_COLORS = {
    "bike": (70, 110, 200),
    "fork": (120, 140, 160),
    "front_wheel": (60, 60, 60),
    "rear_wheel": (60, 60, 60),
    "neck": (160, 160, 160),
    "yoll": (110, 110, 110),
    "head": (230, 130, 40),
}


def _vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    tri = vertices[faces]
    face_n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(normals, faces[:, k], face_n)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)


def _log_geometry(rec: Any, robot_path: str, ep: Episode) -> None:
    """Each body's boxes and meshes as static entities below the body (they move with its transform)."""
    import rerun as rr

    bodies = ep.meta["body_names"]
    counters: dict[tuple[int, str], int] = {}
    for g in range(len(ep["geom_body"])):
        body, role, kind = int(ep["geom_body"][g]), str(ep["geom_role"][g]), str(ep["geom_kind"][g])
        k = counters.get((body, role), 0)
        counters[(body, role)] = k + 1
        name = bodies[body]
        path = f"{robot_path}/{name}/{role}_{k}"
        color = BODY_COLORS.get(name, (180, 180, 180))
        if kind == "box":
            rec.log(
                path,
                rr.Boxes3D(
                    centers=[ep["geom_pos"][g]],
                    half_sizes=[ep["geom_half"][g]],
                    quaternions=[rr.Quaternion(xyzw=ep["geom_quat"][g])],
                    colors=[color],
                    fill_mode="solid",
                ),
                static=True,
            )
        else:
            v0, nv = ep["geom_vertex_span"][g]
            f0, nf = ep["geom_face_span"][g]
            verts = ep["mesh_vertices"][v0 : v0 + nv].astype(np.float32)
            faces = ep["mesh_faces"][f0 : f0 + nf].astype(np.uint32)
            rec.log(
                path,
                rr.Mesh3D(
                    vertex_positions=verts,
                    triangle_indices=faces,
                    vertex_normals=_vertex_normals(verts, faces.astype(np.int64)),
                    albedo_factor=color,
                ),
                static=True,
            )


def _log_bodies(rec: Any, robot_path: str, ep: Episode, slot: int, times: Any) -> None:
    import rerun as rr

    for b, name in enumerate(ep.meta["body_names"]):
        rec.send_columns(
            f"{robot_path}/{name}",
            indexes=[times],
            columns=rr.Transform3D.columns(
                translation=ep["body_pos"][:, slot, b].astype(np.float32),
                quaternion=ep["body_quat"][:, slot, b].astype(np.float32),
            ),
        )


def _log_scene(rec: Any, root: str, ep: Episode, slot: int) -> None:
    """Obstacle boxes (again wherever a reset moved them) and the bike's path, split at episode ends."""
    import rerun as rr

    center, half = ep["obstacle_center"][:, slot], ep["obstacle_half_extents"][:, slot]
    yaw = ep["obstacle_yaw"][:, slot]
    if center.shape[1]:
        changed = np.ones(len(center), dtype=bool)
        changed[1:] = np.any(np.abs(np.diff(center, axis=0)) + np.abs(np.diff(half, axis=0)) > 1e-6, axis=(1, 2))
        for t in np.flatnonzero(changed):
            rec.set_time(TIMELINE, duration=float(ep.time[t]))
            quats = [rr.Quaternion(xyzw=[0.0, 0.0, np.sin(a / 2), np.cos(a / 2)]) for a in yaw[t]]
            rec.log(
                f"{root}/obstacles",
                rr.Boxes3D(
                    centers=center[t], half_sizes=half[t], quaternions=quats, colors=[(150, 120, 90)], fill_mode="solid"
                ),
            )
        rec.reset_time()
    root_body = ep.meta["body_names"].index("bike") if "bike" in ep.meta["body_names"] else 0
    path = ep["body_pos"][:, slot, root_body]
    ends = np.flatnonzero(ep["done"][:, slot]) + 1
    strips = [s for s in np.split(path, ends) if len(s) > 1]
    if strips:
        rec.log(f"{root}/trail", rr.LineStrips3D(strips, colors=[(70, 110, 200)], radii=0.01), static=True)


def _series(rec: Any, path: str, label: str, values: np.ndarray, times: Any) -> None:
    import rerun as rr

    rec.log(path, rr.SeriesLines(names=label), static=True)
    rec.send_columns(path, indexes=[times], columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)))


def _log_plots(rec: Any, plots: str, ep: Episode, slot: int, times: Any) -> None:
    """Commands vs measured, rewards, joint positions/setpoints, torques, power, contact forces."""
    meta = ep.meta
    for cmd in meta["commands"]:
        values = ep[f"command.{cmd['name']}"][:, slot]
        measured = ep.arrays.get(f"measured.{cmd['name']}")
        for i, comp in enumerate(cmd["layout"]):
            base = f"{plots}/commands/{cmd['name']}/{comp.split(' ')[0]}"
            _series(rec, f"{base}/command", f"{comp} command", values[:, i], times)
            if measured is not None and i < measured.shape[2]:
                _series(rec, f"{base}/measured", f"{comp} measured", measured[:, slot, i], times)
    for r, name in enumerate(meta["reward_names"]):
        _series(rec, f"{plots}/rewards/{name}", name, ep["reward_terms"][:, slot, r], times)
    _series(rec, f"{plots}/rewards/total", "total reward", ep["reward"][:, slot], times)
    for j, (joint, kind) in enumerate(zip(meta["joint_names"], meta["setpoint_kind"])):
        measured = ep["joint_vel"] if kind == "velocity" else ep["joint_pos"]
        quantity = "velocity" if kind == "velocity" else "position"
        _series(rec, f"{plots}/joints/{joint}/{quantity}", f"{joint} {quantity}", measured[:, slot, j], times)
        _series(rec, f"{plots}/joints/{joint}/setpoint", f"{joint} setpoint", ep["setpoints"][:, slot, j], times)
        _series(rec, f"{plots}/torques/{joint}", f"{joint} torque [Nm]", ep["torque"][:, slot, j], times)
        _series(rec, f"{plots}/power/{joint}", f"{joint} power [W]", ep["power"][:, slot, j], times)
    _series(rec, f"{plots}/power/total", "total mechanical power [W]", ep["power"][:, slot].sum(axis=1), times)
    if "electrical_power" in ep.arrays:  # recordings made before the battery model lack these
        _series(rec, f"{plots}/power/electrical", "electrical power, peak [W]", ep["electrical_power"][:, slot], times)
        _series(rec, f"{plots}/power/bus_voltage", "bus voltage, lowest [V]", ep["bus_voltage"][:, slot], times)
    for c, body in enumerate(meta["contact_bodies"]):
        _series(rec, f"{plots}/contacts/{body}", f"{body} contact force [N]", ep["contact_force"][:, slot, c], times)
    _series(rec, f"{plots}/episode/done", "episode end", ep["done"][:, slot].astype(np.float64), times)


def _blueprint(env_ids: list[int]) -> Any:
    import rerun.blueprint as rrb

    def plots(group: str, name: str) -> Any:
        return rrb.TimeSeriesView(origin="/", contents=[f"+ /env_{e}/plots/{group}/**" for e in env_ids], name=name)

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/", name="robots"),
            rrb.Vertical(
                plots("commands", "commands vs measured"),
                plots("rewards", "rewards"),
                plots("joints", "joints and setpoints"),
                rrb.Tabs(plots("torques", "torques"), plots("power", "power"), plots("contacts", "contact forces")),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


def write_rrd(episode: Episode, path: str | Path, application_id: str = "umv_lab") -> Path:
    """Write ``episode`` as a rerun recording at ``path`` (its own RecordingStream; no viewer, no server)."""
    import rerun as rr

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    env_ids = [int(e) for e in episode.meta["env_ids"]]
    rec = rr.RecordingStream(application_id, recording_id=str(uuid.uuid4()))
    rec.save(str(path), default_blueprint=_blueprint(env_ids))
    task = episode.meta.get("task") or "episode"
    rec.send_recording_name(f"{task}: envs {', '.join(map(str, env_ids))}")
    rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    times = rr.TimeColumn(TIMELINE, duration=episode.time.astype(np.float64))
    for slot, env_id in enumerate(env_ids):
        root = f"/env_{env_id}"
        rec.log(root, rr.Transform3D(translation=[0.0, ENV_SPACING * slot, 0.0]), static=True)
        _log_geometry(rec, f"{root}/robot", episode)
        _log_bodies(rec, f"{root}/robot", episode, slot, times)
        _log_scene(rec, root, episode, slot)
        _log_plots(rec, f"{root}/plots", episode, slot, times)
    rec.flush()
    rec.disconnect()
    return path
