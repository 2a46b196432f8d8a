"""Any recorded rollout as a reference: an :class:`~umv_lab.replay.episode.Episode` (the ``.npz`` that
``umv play record=`` and the episode recorder write) turned into a :class:`ReferenceMotion`.

The recorder keeps the bike frame's pose, its body-frame linear velocity (of its centre of mass, Newton's
convention) and world angular velocity, and the actuated joints. The reference's base velocity is the frame
origin's: ``v_origin = v_com - omega x (R c)`` with ``c`` the bike link's nominal centre of mass. The passive front
wheel is not recorded: it is taken to turn as the rear wheel (same radius, both rolling), and ``meta["filled"]``
says so. A recording that holds an obstacle box raised at the first frame carries it as the scene's table.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from umv_lab.mdp.terrain import MIN_HEIGHT
from umv_lab.motion.keyframes import rotation_matrices
from umv_lab.motion.reference import ReferenceFormatError, ReferenceMotion
from umv_lab.replay.episode import Episode
from umv_lab.robot import params as robot_params


def root_com_offset(version: str) -> np.ndarray:
    """The bike link's nominal centre of mass in its frame ``(3,)`` (the root body of ``version``)."""
    bike = next(link for link in robot_params.UMV.links_for(version) if link.name == "bike")
    return np.asarray(bike.com_local, float)


def origin_velocity(quat: np.ndarray, v_com: np.ndarray, omega: np.ndarray, version: str) -> np.ndarray:
    """The root origin's world velocity ``(T, 3)`` from the root COM's ``v_com`` (what the simulator holds), the
    orientation ``quat (T, 4)`` xyzw and the angular velocity ``omega (T, 3)``: ``v_com - omega x (R com_local)``."""
    lever = np.einsum("tij,j->ti", rotation_matrices(quat), root_com_offset(version))
    return v_com - np.cross(omega, lever)


def episode_end(episode: Episode, slot: int, first: int = 0) -> int:
    """The last frame of the episode of recorded env ``slot`` that runs at frame ``first``: the frame before the next
    ``done`` (the recorder captures after the step, so a done frame already shows the reset state), or the last."""
    done = np.asarray(episode["done"][first + 1 :, slot]).astype(bool)
    hits = np.flatnonzero(done)
    return first + int(hits[0]) if len(hits) else episode.num_steps - 1


def scene_of(episode: Episode, slot: int, frame: int = 0) -> dict[str, Any]:
    """``{"table": {...}}`` of the first obstacle box raised at ``frame`` (centre, half sizes, height), else ``{}``."""
    if "obstacle_center" not in episode.arrays or episode["obstacle_center"].shape[2] == 0:
        return {}
    center = episode["obstacle_center"][frame, slot]
    half = episode["obstacle_half_extents"][frame, slot]
    tops = center[:, 2] + half[:, 2]
    raised = np.flatnonzero(tops >= MIN_HEIGHT)
    if not len(raised):
        return {}
    b = int(raised[0])
    return {
        "table": {
            "center": [float(center[b, 0]), float(center[b, 1])],
            "half": [float(half[b, 0]), float(half[b, 1])],
            "height": float(tops[b]),
        }
    }


def reference_from_episode(
    episode: Episode,
    slot: int = 0,
    first: int = 0,
    last: int | None = None,
    name: str | None = None,
    scene: dict[str, Any] | None = None,
) -> ReferenceMotion:
    """Frames ``first..last`` (default: to the end of that episode, :func:`episode_end`) of recorded env ``slot`` as a
    reference, its time from 0. ``scene`` defaults to the recording's raised obstacle (:func:`scene_of`)."""
    meta = episode.meta
    if not 0 <= slot < len(meta.get("env_ids", [])):
        raise ReferenceFormatError(f"episode: slot {slot} not recorded; slots 0..{len(meta.get('env_ids', [])) - 1}")
    end = episode_end(episode, slot, first) if last is None else int(last)
    if end - first < 1:
        raise ReferenceFormatError(f"episode: frames {first}..{end} of slot {slot}: a reference needs 2 frames or more")
    frames = slice(first, end + 1)
    root = meta["body_names"].index("bike")
    pos = episode["body_pos"][frames, slot, root].astype(np.float64)
    quat = episode["body_quat"][frames, slot, root].astype(np.float64)
    v_com = np.einsum("tij,tj->ti", rotation_matrices(quat), episode["root_lin_vel_b"][frames, slot].astype(np.float64))
    omega = episode["root_ang_vel_w"][frames, slot].astype(np.float64)
    names = list(meta["joint_names"])
    q = episode["joint_pos"][frames, slot].astype(np.float64)
    qd = episode["joint_vel"][frames, slot].astype(np.float64)
    filled = []
    if "q_f" not in names and "q_w" in names:
        w = names.index("q_w")
        names.append("q_f")
        q, qd = np.concatenate((q, q[:, w : w + 1]), 1), np.concatenate((qd, qd[:, w : w + 1]), 1)
        filled.append("q_f from q_w")
    dt = float(meta["step_dt"])
    return ReferenceMotion(
        time=np.arange(end - first + 1) * dt,
        base_pos=pos,
        base_quat=quat,
        base_lin_vel=origin_velocity(quat, v_com, omega, meta.get("robot_version", "locked")),
        base_ang_vel=omega,
        joint_names=tuple(names),
        joint_pos=q,
        joint_vel=qd,
        meta={
            "name": name or f"{meta.get('task') or 'rollout'}_env{meta['env_ids'][slot]}",
            "source": f"episode: task {meta.get('task')}, env {meta['env_ids'][slot]}, frames {first}-{end}",
            "robot_version": meta.get("robot_version", "locked"),
            "scene": scene_of(episode, slot, first) if scene is None else scene,
            "filled": filled,
        },
    ).validate("episode")
