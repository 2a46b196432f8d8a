"""The best open-loop flip of the flip probe (``flip.py``) as a reference motion for the imitation tasks.

The keyframe flip (``motion/flip.py``) is the paper's kind of start: a reference that need not be physically
consistent, made better round by round by IMI. The probe's flip is the other kind: a rollout of the simulated
robot itself, so every frame of it is reachable, only open loop (no balance after the landing, no randomisation).
World 0's states of one replay of the profile, from the start to :data:`~umv_lab.capability.flip.CHECK_S` after
the landing, at the policy rate, in the format of ``motion/reference.py`` (the root origin's velocity, from the
simulator's COM velocity). Flat ground only: a flip off a table would need the table in the reference's scene.

``python -m umv_lab.capability.flip speed=2 flight=0.6 reference=<file.npz>`` searches and writes it; train on it
with ``umv train task=flip env.commands.phase.params.reference=<file.npz> env.commands.phase.params.generator=null``.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from umv_lab.capability.flip import CHECK_S, SECONDS, FlipRig
from umv_lab.errors import ConfigError
from umv_lab.motion.from_episode import origin_velocity
from umv_lab.motion.reference import ReferenceMotion


def reference_from_frames(
    frames: list[dict[str, torch.Tensor]],
    dt: float,
    joint_names: tuple[str, ...],
    name: str,
    source: str,
    version: str = "locked",
) -> ReferenceMotion:
    """A reference from a world's :meth:`FlipRig.state` frames ``dt`` apart (the origin's velocity from the COM's)."""
    if len(frames) < 2:
        raise ConfigError(f"flip reference: {len(frames)} frame(s); a reference needs 2 or more")

    def stack(key: str) -> np.ndarray:
        return torch.stack([f[key] for f in frames]).cpu().double().numpy()

    quat, omega = stack("quat"), stack("ang_vel")
    return ReferenceMotion(
        time=np.arange(len(frames)) * dt,
        base_pos=stack("pos"),
        base_quat=quat,
        base_lin_vel=origin_velocity(quat, stack("lin_vel_com"), omega, version),
        base_ang_vel=omega,
        joint_names=tuple(joint_names),
        joint_pos=stack("joint_pos"),
        joint_vel=stack("joint_vel"),
        meta={"name": name, "source": source, "robot_version": version, "scene": {}},
    ).validate("flip reference")


def record_flip(
    rig: FlipRig, params: torch.Tensor, speed: float = 0.0, max_flight: float = 0.0, name: str = "flip_open_loop"
) -> ReferenceMotion:
    """Replay profile ``params (dim,)`` in every world of ``rig`` and keep world 0's frames up to ``CHECK_S`` after
    its landing (all of the rollout if it never lands)."""
    if rig.table > 0.0:
        raise ConfigError("flip reference: flat ground only (table=0); a table would have to join the scene")
    frames: list[dict[str, torch.Tensor]] = []
    batch = params.to(rig.dev).expand(rig.num_envs, -1).contiguous()
    _, figures = rig.rollout(batch, speed, max_flight=max_flight, frames=frames)
    land_at = float(figures["land_at"][0])
    end_s = min(land_at + CHECK_S, SECONDS) if math.isfinite(land_at) else SECONDS
    dt = rig.sim.step_dt
    kept = frames[: round(end_s / dt) + 1]
    source = f"capability.flip open loop: speed {speed:g} m/s, flight cap {max_flight:g} s, landing {land_at:.2f} s"
    return reference_from_frames(kept, dt, tuple(rig.sim.robot.joint_names), name, source)
