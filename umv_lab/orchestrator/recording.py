"""Recordings of orchestrated runs: a rerun ``.rrd`` of a few runs, and the traces of all runs for the picture.

:class:`Recorder` (a run hook) stores the first ``count`` runs of a batch step by step in the replay format of
``umv_lab/replay/episode.py`` (so ``umv replay`` reads the ``.npz`` too), with the FSM's node as a plot and
every command of the repertoire's policies; :func:`write_rrd` writes it with the replay's layout plus the
orchestrator's own entities: the node switches as a text log, the waypoints, the regions (foam pile) and the
planned paths. :class:`Trace` keeps every run's path and node for :mod:`umv_lab.orchestrator.plots`.
"""

from __future__ import annotations

import uuid
from pathlib import Path
from typing import Any

import numpy as np

from umv_lab.orchestrator.fsm import RUNNING, Fsm
from umv_lab.orchestrator.state import SENSED, Frame
from umv_lab.replay.episode import FORMAT_VERSION, Episode


class Trace:
    """Root positions ``(T, N, 3)``, nodes ``(T, N)`` and run status of every robot, per step."""

    def __init__(self) -> None:
        self.pos: list[np.ndarray] = []
        self.node: list[np.ndarray] = []
        self.running: list[np.ndarray] = []

    def capture(self, fsm: Fsm, frame: Frame, backend: Any) -> None:
        self.pos.append(frame.state.root_pos.copy())
        self.node.append(fsm.node.copy())
        self.running.append(fsm.status == RUNNING)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.stack(self.pos), np.stack(self.node), np.stack(self.running)


class Recorder:
    """Captures runs ``0 .. count-1`` of a batch after each step (a run hook)."""

    def __init__(self, fsm: Fsm, backend: Any, count: int, first_run: int = 0) -> None:
        self.slots = list(range(min(count, fsm.n)))
        self.first_run = first_run
        self.frames: list[dict[str, np.ndarray]] = []
        self.switch_log: list[tuple[float, int, str]] = []
        self.backend = backend
        self.commands: dict[str, int] = {}
        self.layouts: dict[str, list[str]] = {}
        for node in fsm.nodes:
            for c in node.policy.contract["commands"]:
                self.commands.setdefault(c["name"], int(c["dim"]))
                self.layouts.setdefault(
                    c["name"], list(c.get("layout") or [f"{c['name']}_{i}" for i in range(int(c["dim"]))])
                )
        velocity = {j for nd in fsm.nodes for j, k in zip(nd.policy.joints, nd.policy.is_velocity) if k}
        self.velocity = np.array([j in velocity for j in backend.motor_joints])
        self.motor_cols = [backend.joint_names.index(j) for j in backend.motor_joints]
        self.starts: np.ndarray | None = None

    def capture(self, fsm: Fsm, frame: Frame, backend: Any) -> None:
        s, st = self.slots, frame.state
        if self.starts is None:
            self.starts = st.root_pos[s, :2].copy()
        qd = st.joint_vel[:, self.motor_cols]
        torque = frame.telemetry["torque"]
        rec = {
            "body_pos": st.body_pos,
            "body_quat": st.body_quat,
            "root_lin_vel_b": frame.lin_vel_b,
            "root_ang_vel_w": st.ang_vel_w,
            "joint_pos": st.joint_pos[:, self.motor_cols],
            "joint_vel": qd,
            "actions": np.pad(fsm.last_action, ((0, 0), (0, max(0, len(self.motor_cols) - fsm.max_action))))[
                :, : len(self.motor_cols)
            ],
            "setpoints": np.where(self.velocity, fsm.qd_des, fsm.q_des),
            "torque": torque,
            "power": torque * qd,
            "electrical_power": frame.telemetry["peak_electrical_power"],
            "bus_voltage": frame.telemetry["bus_voltage"],
            "contact_force": np.stack([frame.contact.get(b, np.zeros(fsm.n)) for b in SENSED], 1),
            "reward": np.zeros(fsm.n),
            "reward_terms": np.zeros((fsm.n, 0)),
            "done": fsm.status != RUNNING,
            "terminated": fsm.status > 1,
            "obstacle_center": np.broadcast_to(frame.boxes[:, :3], (fsm.n, *frame.boxes[:, :3].shape)),
            "obstacle_half_extents": np.broadcast_to(frame.boxes[:, 3:6], (fsm.n, *frame.boxes[:, 3:6].shape)),
            "obstacle_yaw": np.broadcast_to(frame.boxes[:, 6], (fsm.n, len(frame.boxes))),
            "command.fsm": fsm.node[:, None].astype(np.float64),
            "measured.twist": np.stack((frame.lin_vel_b[:, 0], st.ang_vel_w[:, 2]), 1),
        }
        for name, dim in self.commands.items():
            rec[f"command.{name}"] = fsm.commands.get(name, np.zeros((fsm.n, dim)))
        t = float(fsm.elapsed.max())
        for i in s:
            if fsm.just_switched[i]:
                self.switch_log.append(
                    (t, i, f"{fsm.edge_name(int(fsm.entered_by[i]))}: now {fsm.names[int(fsm.node[i])]}")
                )
        self.frames.append(
            {k: np.asarray(v)[s].astype(bool if k in ("done", "terminated") else np.float32) for k, v in rec.items()}
        )

    def episode(self, fsm: Fsm, rep: Any) -> Episode:
        """The captured steps as a replay :class:`Episode` (env ids: the run numbers)."""
        from umv_lab.deploy.recording import mujoco_geometry

        arrays = {k: np.stack([f[k] for f in self.frames]) for k in self.frames[0]}
        arrays["time"] = np.arange(1, len(self.frames) + 1) * fsm.dt
        b = self.backend
        if hasattr(b, "batch"):
            arrays.update(mujoco_geometry(b.batch.model))
        else:
            from umv_lab.replay.episode import robot_geometry

            arrays.update(robot_geometry(b.sim))
        legend = "node " + ", ".join(f"{k}={n}" for k, n in enumerate(fsm.names))
        commands = [{"name": "fsm", "func": "fsm", "layout": [legend], "measured": []}]
        for name in self.commands:
            measured = ["lin_vel_x", "yaw_rate"] if name == "twist" else []
            commands.append({"name": name, "func": name, "layout": self.layouts[name], "measured": measured})
        meta = {
            "format_version": FORMAT_VERSION,
            "task": f"orchestrated {rep.name}",
            "formulation": "orchestrator",
            "robot_version": rep.robot[0],
            "step_dt": fsm.dt,
            "env_ids": [self.first_run + i for i in self.slots],
            "body_names": list(b.body_names),
            "joint_names": list(b.motor_joints),
            "setpoint_kind": ["velocity" if v else "position" for v in self.velocity],
            "reward_names": [],
            "contact_bodies": list(SENSED),
            "commands": commands,
            "simulator": "mujoco" if hasattr(b, "batch") else "newton",
            "nodes": fsm.names,
            "switches": [[t, self.first_run + i, text] for t, i, text in self.switch_log],
        }
        return Episode(arrays, meta)


def write_rrd(ep: Episode, path: str | Path, rep: Any, plan: Any = None) -> Path:
    """``ep`` as a rerun recording (the replay layout of ``umv_lab.replay.rerun_writer``) plus the world's waypoints
    and regions, the planned paths and the node switches of every recorded run."""
    import rerun as rr

    from umv_lab.replay import rerun_writer as rw

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    env_ids = [int(e) for e in ep.meta["env_ids"]]
    rec = rr.RecordingStream("umv_lab", recording_id=str(uuid.uuid4()))
    rec.save(str(path), default_blueprint=rw._blueprint(env_ids))
    rec.send_recording_name(f"{ep.meta['task']}: runs {', '.join(map(str, env_ids))}")
    rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    times = rr.TimeColumn(rw.TIMELINE, duration=ep.time.astype(np.float64))
    world = rep.world
    for slot, env_id in enumerate(env_ids):
        root = f"/env_{env_id}"
        rec.log(root, rr.Transform3D(translation=[0.0, rw.ENV_SPACING * slot, 0.0]), static=True)
        rw._log_geometry(rec, f"{root}/robot", ep)
        rw._log_bodies(rec, f"{root}/robot", ep, slot, times)
        rw._log_scene(rec, root, ep, slot)
        rw._log_plots(rec, f"{root}/plots", ep, slot, times)
        for name, pts in world.waypoints.items():
            p3 = np.concatenate((pts, np.full((len(pts), 1), 0.02)), 1)
            labels = [f"WP{k + 1}" for k in range(len(pts))]
            points = rr.Points3D(p3, radii=0.08, colors=[(230, 60, 60)], labels=labels)
            rec.log(f"{root}/world/waypoints/{name}", points, static=True)
            rec.log(f"{root}/world/waypoints/{name}/line", rr.LineStrips3D([p3], colors=[(230, 60, 60)]), static=True)
        for r in world.regions:
            box = rr.Boxes3D(
                centers=[[*r.center, 0.05]],
                half_sizes=[[r.size[0] / 2, r.size[1] / 2, 0.05]],
                quaternions=[rr.Quaternion(xyzw=[0, 0, np.sin(r.yaw / 2), np.cos(r.yaw / 2)])],
                colors=[(250, 170, 60, 120)],
                fill_mode="solid",
                labels=[r.name],
            )
            rec.log(f"{root}/world/regions/{r.name}", box, static=True)
        for t, run, text in ep.meta.get("switches", []):
            if run == env_id:
                rec.set_time(rw.TIMELINE, duration=float(t))
                rec.log(f"{root}/fsm", rr.TextLog(text))
        rec.reset_time()
        if plan is not None:
            start = ep["body_pos"][0, slot, ep.meta["body_names"].index("bike"), :2].astype(np.float64)
            pts, n = plan.paths(start[None])
            line = np.concatenate((pts[0, : int(n[0])], np.full((int(n[0]), 1), 0.03)), 1)
            rec.log(f"{root}/world/plan", rr.LineStrips3D([line], colors=[(40, 170, 90)], radii=0.015), static=True)
    rec.flush()
    rec.disconnect()
    return path
