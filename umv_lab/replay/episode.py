"""Record what a few environments did, step by step, into numpy arrays saved as one ``.npz``.

No rerun here: a GPU machine without rerun records ``.npz`` files and the ``.rrd`` is built elsewhere
(``umv replay <episode.npz>``). Arrays are ``(T, E, ...)`` for T policy steps of E recorded environments;
``meta`` (JSON) names every column. The robot's geometry (collision shapes of the Newton model, plus
primitive stand-ins for bodies without a collider) is stored in body frames so that the file is
self-contained.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # torch only where an env is recorded: the Episode file format itself needs numpy alone
    import torch

FORMAT_VERSION = 1


def _twist_measured(robot: Any) -> torch.Tensor:
    import torch

    return torch.stack((robot.root_lin_vel_b[:, 0], robot.root_ang_vel_w[:, 2]), dim=1)


# command func -> (names of the measured components, how to measure them from RobotData)
MEASURED: dict[str, tuple[tuple[str, ...], Callable[[Any], torch.Tensor]]] = {
    "twist": (
        ("lin_vel_x", "yaw_rate"),
        _twist_measured,
    ),
}


@dataclass
class Episode:
    """Recorded arrays plus ``meta`` (names, dt, task); :meth:`save` / :meth:`load` as ``.npz``."""

    arrays: dict[str, np.ndarray]
    meta: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, key: str) -> np.ndarray:
        return self.arrays[key]

    @property
    def time(self) -> np.ndarray:
        """Time of each recorded step [s] ``(T,)``."""
        return self.arrays["time"]

    @property
    def num_steps(self) -> int:
        return int(self.arrays["time"].shape[0])

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (a compressed ``.npz``; no pickled objects)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, meta_json=np.array(json.dumps(self.meta)), **self.arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> Episode:
        """Read an episode written by :meth:`save`."""
        with np.load(Path(path), allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files if k != "meta_json"}
            meta = json.loads(str(data["meta_json"]))
        return cls(arrays, meta)


# ---------------------------------------------------------------------------------------- geometry
def _quat_xyzw_y(angle: float) -> list[float]:
    return [0.0, math.sin(angle / 2.0), 0.0, math.cos(angle / 2.0)]


def _rotation_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _quat_apply(q_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate points ``v (P, 3)`` by the unit quaternion ``q`` (x, y, z, w)."""
    xyz, w = np.asarray(q_xyzw[:3], dtype=np.float64), float(q_xyzw[3])
    t = 2.0 * np.cross(xyz, v)
    return v + w * t + np.cross(xyz, t)


class _GeometryBuilder:
    """Collects boxes and triangle meshes, each attached to a body, in that body's frame."""

    def __init__(self) -> None:
        self.rows: list[dict[str, Any]] = []
        self.vertices: list[np.ndarray] = []
        self.faces: list[np.ndarray] = []
        self._nv = 0
        self._nf = 0

    def box(self, body: int, role: str, pos, quat, half) -> None:
        self.rows.append(dict(body=body, role=role, kind="box", pos=pos, quat=quat, half=half, v=(0, 0), f=(0, 0)))

    def mesh(self, body: int, role: str, vertices: np.ndarray, faces: np.ndarray) -> None:
        v, f = np.asarray(vertices, dtype=np.float32), np.asarray(faces, dtype=np.int32).reshape(-1, 3)
        self.vertices.append(v)
        self.faces.append(f)
        span_v, span_f = (self._nv, len(v)), (self._nf, len(f))
        self._nv += len(v)
        self._nf += len(f)
        identity = [0.0, 0.0, 0.0, 1.0]
        self.rows.append(
            dict(body=body, role=role, kind="mesh", pos=[0.0] * 3, quat=identity, half=[0.0] * 3, v=span_v, f=span_f)
        )

    def arrays(self) -> dict[str, np.ndarray]:
        rows = self.rows
        return {
            "geom_body": np.array([r["body"] for r in rows], dtype=np.int32),
            "geom_kind": np.array([r["kind"] for r in rows], dtype="<U8"),
            "geom_role": np.array([r["role"] for r in rows], dtype="<U12"),
            "geom_pos": np.array([r["pos"] for r in rows], dtype=np.float32).reshape(-1, 3),
            "geom_quat": np.array([r["quat"] for r in rows], dtype=np.float32).reshape(-1, 4),
            "geom_half": np.array([r["half"] for r in rows], dtype=np.float32).reshape(-1, 3),
            "geom_vertex_span": np.array([r["v"] for r in rows], dtype=np.int64).reshape(-1, 2),
            "geom_face_span": np.array([r["f"] for r in rows], dtype=np.int64).reshape(-1, 2),
            "mesh_vertices": np.concatenate(self.vertices) if self.vertices else np.zeros((0, 3), np.float32),
            "mesh_faces": np.concatenate(self.faces) if self.faces else np.zeros((0, 3), np.int32),
        }


def _primitive_mesh(shape_type: int, scale: np.ndarray) -> Any:
    """A trimesh of a sphere / capsule / cylinder shape (Newton: radius, half height along z)."""
    import newton
    import trimesh

    if shape_type == int(newton.GeoType.SPHERE):
        return trimesh.creation.icosphere(subdivisions=2, radius=float(scale[0]))
    if shape_type == int(newton.GeoType.CAPSULE):
        return trimesh.creation.capsule(height=2.0 * float(scale[1]), radius=float(scale[0]), count=[16, 8])
    if shape_type == int(newton.GeoType.CYLINDER):
        return trimesh.creation.cylinder(radius=float(scale[0]), height=2.0 * float(scale[1]), sections=24)
    return None


def robot_geometry(sim: Any) -> dict[str, np.ndarray]:
    """Geometry arrays (``geom_*``, ``mesh_*``) of one robot from world 0 of the Newton model.

    Collision shapes (boxes, tyre and head meshes) come from the model; bodies without a collider (neck,
    fork) get visual stand-ins from the robot parameters (their mass elements as boxes and cylinders).
    """
    import newton
    import trimesh

    from umv_lab.robot.params import UMV

    model, layout = sim.model, sim.layout
    shape_type = model.shape_type.numpy()
    shape_scale = model.shape_scale.numpy()
    shape_tf = model.shape_transform.numpy()
    shape_body = model.shape_body.numpy()
    geo = _GeometryBuilder()
    with_collider = set()
    for s in layout.robot_shape_local.tolist():
        body, kind = int(shape_body[s]) % layout.bodies_per_world, int(shape_type[s])
        pos, quat, scale = shape_tf[s, :3], shape_tf[s, 3:7], shape_scale[s]
        with_collider.add(body)
        if kind == int(newton.GeoType.BOX):
            geo.box(body, "collision", pos.tolist(), quat.tolist(), scale.tolist())
            continue
        if kind in (int(newton.GeoType.MESH), int(newton.GeoType.CONVEX_MESH)):
            src = model.shape_source[s]
            verts, faces = np.asarray(src.vertices) * scale, np.asarray(src.indices)
        else:
            prim = _primitive_mesh(kind, scale)
            if prim is None:
                continue
            verts, faces = np.asarray(prim.vertices), np.asarray(prim.faces)
        geo.mesh(body, "collision", _quat_apply(quat, verts) + pos, faces)
    links = {link.name: link for link in UMV.links_for(sim.cfg.robot_version)}
    for body, name in enumerate(layout.body_names):
        if body in with_collider or name not in links:
            continue
        origin = np.asarray(links[name].origin)
        for part in links[name].parts:
            center = np.asarray(part.center) - origin
            if part.shape == "box":
                geo.box(body, "visual", center.tolist(), _quat_xyzw_y(part.pitch), (np.asarray(part.size) / 2).tolist())
                continue
            ro, _, length = part.size
            cyl = trimesh.creation.cylinder(radius=ro, height=length, sections=16)  # axis z
            turn = {
                "x": trimesh.transformations.rotation_matrix(math.pi / 2, [0, 1, 0]),
                "y": trimesh.transformations.rotation_matrix(-math.pi / 2, [1, 0, 0]),
            }.get(part.axis)
            verts = np.asarray(cyl.vertices) if turn is None else np.asarray(cyl.vertices) @ turn[:3, :3].T
            geo.mesh(body, "visual", verts @ _rotation_y(part.pitch).T + center, np.asarray(cyl.faces))
    return geo.arrays()


# ---------------------------------------------------------------------------------------- recorder
class EpisodeRecorder:
    """Copies the state of environments ``env_ids`` after every :meth:`capture` (call it after ``env.step``).

    Captures stay on the env's device (no host synchronisation per step) and are stacked by :meth:`episode`.
    """

    def __init__(self, env: Any, env_ids: list[int], task: str | None = None) -> None:
        import torch

        if not env_ids or max(env_ids) >= env.num_envs or min(env_ids) < 0:
            raise ValueError(f"env_ids {env_ids} must be within 0..{env.num_envs - 1}")
        self.env = env
        self.env_ids = list(env_ids)
        self.task = task
        self._ids = torch.tensor(self.env_ids, device=env.device)
        sim = env.sim
        self._joint_cols = torch.tensor([sim.robot.joint_index(j) for j in sim.actuator.joint_names], device=env.device)
        self._commands = [(d["name"], d["func"]) for d in env.command_manager.describe()]
        self._frames: list[dict[str, torch.Tensor]] = []

    def _pick(self, x: torch.Tensor) -> torch.Tensor:
        return x.index_select(0, self._ids).detach().clone()

    def capture(self, reward: torch.Tensor, dones: torch.Tensor, extras: dict[str, Any]) -> None:
        """Store this step's state, setpoints, torques, rewards and contact forces of the recorded envs."""
        import torch

        env, sim = self.env, self.env.sim
        robot, act = sim.robot, sim.actuator
        qd = robot.joint_vel.index_select(1, self._joint_cols)
        frame = {
            "body_pos": robot.body_pos,
            "body_quat": robot.body_quat,
            "root_lin_vel_b": robot.root_lin_vel_b,
            "root_ang_vel_w": robot.root_ang_vel_w,
            "joint_pos": robot.joint_pos.index_select(1, self._joint_cols),
            "joint_vel": qd,
            "actions": env.action_manager.action,
            "setpoints": env.action_manager.processed,
            "torque": act.tau,
            "power": act.tau * qd,
            "electrical_power": act.peak_power,
            "bus_voltage": act.min_voltage,
            "contact_force": sim.contacts.peak,
            "reward": reward,
            "reward_terms": env.reward_manager.step_table,
            "done": dones,
            "terminated": extras.get("terminated", torch.zeros_like(dones)),
            "obstacle_center": sim.obstacles.center,
            "obstacle_half_extents": sim.obstacles.half_extents,
            "obstacle_yaw": sim.obstacles.yaw,
        }
        for name, func in self._commands:
            frame[f"command.{name}"] = env.command_manager.get(name)
            if func in MEASURED:
                frame[f"measured.{name}"] = MEASURED[func][1](robot)
        self._frames.append({k: self._pick(v) for k, v in frame.items()})

    def meta(self) -> dict[str, Any]:
        """Names of everything recorded (bodies, joints, terms, command layouts)."""
        env, sim = self.env, self.env.sim
        kinds = [k for t in env.action_manager.describe() for k in t["setpoint_kind"]]
        commands = []
        for d in env.command_manager.describe():
            dim = int(env.command_manager.get(d["name"]).shape[1])
            layout = list(d.get("layout") or [f"{d['name']}_{i}" for i in range(dim)])
            measured = list(MEASURED[d["func"]][0]) if d["func"] in MEASURED else []
            commands.append({"name": d["name"], "func": d["func"], "layout": layout, "measured": measured})
        cfg = env.sim.cfg
        return {
            "format_version": FORMAT_VERSION,
            "task": self.task,
            "formulation": cfg.formulation,
            "robot_version": cfg.robot_version,
            "step_dt": float(env.step_dt),
            "env_ids": self.env_ids,
            "body_names": list(sim.layout.body_names),
            "joint_names": list(sim.actuator.joint_names),
            "setpoint_kind": kinds,
            "reward_names": list(env.reward_manager.names),
            "contact_bodies": list(sim.contacts.bodies),
            "commands": commands,
        }

    def episode(self) -> Episode:
        """All captured steps as an :class:`Episode` (arrays on the host)."""
        import torch

        if not self._frames:
            raise ValueError("nothing recorded: call capture() after env.step()")
        keys = self._frames[0].keys()
        arrays = {k: torch.stack([f[k] for f in self._frames]).cpu().numpy() for k in keys}
        arrays["time"] = (np.arange(1, len(self._frames) + 1) * self.env.step_dt).astype(np.float64)
        arrays.update(robot_geometry(self.env.sim))
        return Episode(arrays, self.meta())
