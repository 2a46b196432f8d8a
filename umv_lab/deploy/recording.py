"""A MuJoCo episode in the replay format (``umv_lab/replay/episode.py``), so ``umv replay`` builds its ``.rrd``.

Arrays ``(T, 1, ...)`` like a recording of one training environment; geometry from the MuJoCo model's
robot geoms (boxes and meshes in body frames). Rewards are not computed in MuJoCo: ``reward`` is zero and
``reward_terms`` has no columns.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from umv_lab.deploy.runtime import Runtime, StepInfo
from umv_lab.replay.episode import FORMAT_VERSION, Episode


def _wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    return np.concatenate((q[..., 1:], q[..., :1]), axis=-1)


def mujoco_geometry(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    """Boxes and meshes of the robot's bodies (not the world's) as the replay ``geom_*``/``mesh_*`` arrays."""
    rows: list[dict[str, Any]] = []
    verts, faces, nv, nf = [], [], 0, 0
    for g in range(model.ngeom):
        body = int(model.geom_bodyid[g])
        if body == 0:
            continue
        kind, pos, quat = model.geom_type[g], model.geom_pos[g], model.geom_quat[g]
        row = {"body": body - 1, "pos": pos.tolist(), "quat": _wxyz_to_xyzw(quat).tolist(), "half": [0.0] * 3}
        if kind == mujoco.mjtGeom.mjGEOM_BOX:
            rows.append({**row, "kind": "box", "half": model.geom_size[g].tolist(), "v": (0, 0), "f": (0, 0)})
        elif kind == mujoco.mjtGeom.mjGEOM_MESH:
            mid = model.geom_dataid[g]
            v0, n_v = model.mesh_vertadr[mid], model.mesh_vertnum[mid]
            f0, n_f = model.mesh_faceadr[mid], model.mesh_facenum[mid]
            rot = np.empty(9)
            mujoco.mju_quat2Mat(rot, quat)
            v = model.mesh_vert[v0 : v0 + n_v] @ rot.reshape(3, 3).T + pos
            verts.append(v.astype(np.float32))
            faces.append(model.mesh_face[f0 : f0 + n_f].astype(np.int32))
            rows.append({**row, "kind": "mesh", "pos": [0.0] * 3, "quat": [0.0, 0.0, 0.0, 1.0], "v": (nv, n_v),
                         "f": (nf, n_f)})  # fmt: skip
            nv, nf = nv + n_v, nf + n_f
    return {
        "geom_body": np.array([r["body"] for r in rows], dtype=np.int32),
        "geom_kind": np.array([r["kind"] for r in rows], dtype="<U8"),
        "geom_role": np.array(["collision"] * len(rows), dtype="<U12"),
        "geom_pos": np.array([r["pos"] for r in rows], dtype=np.float32).reshape(-1, 3),
        "geom_quat": np.array([r["quat"] for r in rows], dtype=np.float32).reshape(-1, 4),
        "geom_half": np.array([r["half"] for r in rows], dtype=np.float32).reshape(-1, 3),
        "geom_vertex_span": np.array([r["v"] for r in rows], dtype=np.int64).reshape(-1, 2),
        "geom_face_span": np.array([r["f"] for r in rows], dtype=np.int64).reshape(-1, 2),
        "mesh_vertices": np.concatenate(verts) if verts else np.zeros((0, 3), np.float32),
        "mesh_faces": np.concatenate(faces) if faces else np.zeros((0, 3), np.int32),
    }


class MujocoRecorder:
    """Collects one runtime's state after each policy step (pass :meth:`capture` as a step hook)."""

    def __init__(self, runtime: Runtime, task: str | None = None) -> None:
        self.rt = runtime
        self.task = task or runtime.contract.get("task")
        self.bodies = runtime._contact_bodies() or ("bike", "head")
        self.frames: list[dict[str, np.ndarray]] = []

    def capture(self, rt: Runtime, info: StepInfo) -> None:
        """Store this step (call after ``rt.step()``, and after a reset that followed it)."""
        d, w = rt.world.data, rt.world
        st = w.state()
        q = np.array([st.joint_pos[j] for j in rt.action_joints])
        qd = np.array([st.joint_vel[j] for j in rt.action_joints])
        tau = rt.torque[rt._to_motor]
        frame = {
            "body_pos": d.xpos[1:].copy(),
            "body_quat": _wxyz_to_xyzw(d.xquat[1:]),
            "root_lin_vel_b": st.lin_vel_b,
            "root_ang_vel_w": st.ang_vel_w,
            "joint_pos": q,
            "joint_vel": qd,
            "actions": info.action,
            "setpoints": info.setpoints,
            "torque": tau,
            "power": tau * qd,
            "electrical_power": np.array(rt.motor.electrical_power),
            "bus_voltage": np.array(rt.motor.bus_voltage),
            "contact_force": np.array([rt.peak_contact.get(b, 0.0) for b in self.bodies]),
            "reward": np.array(0.0),
            "reward_terms": np.zeros(0),
            "done": np.array(info.terminated),
            "terminated": np.array(info.terminated),
            "obstacle_center": rt.boxes[:, :3],
            "obstacle_half_extents": rt.boxes[:, 3:6],
            "obstacle_yaw": rt.boxes[:, 6],
        }
        for name, value in rt.commands.items():
            frame[f"command.{name}"] = value.copy()
        if "twist" in rt.commands:
            frame["measured.twist"] = np.array([st.lin_vel_b[0], st.ang_vel_w[2]])
        self.frames.append({k: np.asarray(v, dtype=np.float32 if k != "done" else bool) for k, v in frame.items()})

    def episode(self) -> Episode:
        """The captured steps as a replay :class:`Episode` (one recorded environment, id 0)."""
        if not self.frames:
            raise ValueError("nothing recorded: capture() after each runtime step")
        rt, c = self.rt, self.rt.contract
        arrays = {k: np.stack([f[k] for f in self.frames])[:, None] for k in self.frames[0]}
        arrays["terminated"] = arrays["terminated"].astype(bool)
        arrays["time"] = np.arange(1, len(self.frames) + 1) * rt.policy_dt
        arrays.update(mujoco_geometry(rt.world.model))
        commands = []
        for cmd in c["commands"]:
            measured = ["lin_vel_x", "yaw_rate"] if cmd["func"] == "twist" else []
            layout = list(cmd.get("layout") or [f"{cmd['name']}_{i}" for i in range(int(cmd["dim"]))])
            commands.append({"name": cmd["name"], "func": cmd["func"], "layout": layout, "measured": measured})
        meta = {
            "format_version": FORMAT_VERSION,
            "task": f"{self.task} (MuJoCo sim2sim: {rt.perturbation.name})",
            "formulation": c.get("formulation"),
            "robot_version": c.robot[0],
            "step_dt": rt.policy_dt,
            "env_ids": [0],
            "body_names": list(rt.world.body_names),
            "joint_names": list(rt.action_joints),
            "setpoint_kind": list(c["setpoint_kind"]),
            "reward_names": [],
            "contact_bodies": list(self.bodies),
            "commands": commands,
            "simulator": "mujoco",
            "policy": str(c.path),
        }
        return Episode(arrays, meta)


def record_episode(runtime: Runtime, path: str | Path, run: Any) -> Path:
    """Run ``run(step_hook)`` (an episode driver taking a step hook) while recording; save ``path`` (.npz)."""
    rec = MujocoRecorder(runtime)
    run(rec.capture)
    return rec.episode().save(path)
