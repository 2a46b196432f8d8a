"""Reference state initialisation (RSI, Table S8(B, C, F), motion-imitation column): half the episodes start at
the reference's start, half at a random phase along it; base and joint states from the reference plus the table's
noise. Reading of the printed phase range U[-0.9, 0.9]: ``docs/imitation_tasks.md``."""

from __future__ import annotations

from typing import Any

import torch
import warp as wp

from umv_lab.managers.registry import register
from umv_lab.mdp.imitation import imitation_state
from umv_lab.mdp.indexing import cached_tensor
from umv_lab.mdp.sampling import uniform_columns
from umv_lab.utils.math import quat_from_euler_xyz, quat_mul, quat_rotate

BASE_NOISE = ("x", "y", "z", "roll", "pitch", "yaw", "lin_vel_x", "lin_vel_y", "lin_vel_z")
SPIN_NOISE = ("ang_vel_x", "ang_vel_y", "ang_vel_z")


def root_com(env: Any) -> torch.Tensor:
    """Each world's root-body centre of mass in the body frame ``(N, 3)`` (a view: randomised CoMs included)."""
    key = ("root_com_view",)
    cache = env.tensor_cache
    if key not in cache:
        sim = env.sim
        com = wp.to_torch(sim.model.body_com).view(env.num_envs, sim.layout.bodies_per_world, 3)
        cache[key] = com[:, sim.layout.root_body]
    return cache[key]


def _joint_noise(env: Any, ranges: dict | None) -> torch.Tensor:
    """``(N, J)`` draws from ``U[lo, hi]`` for the joints named in ``ranges`` (0 for the others)."""
    names = env.robot.joint_names
    out = torch.zeros(env.num_envs, len(names), device=env.device)
    items = list((ranges or {}).items())
    if not items:
        return out
    cols = cached_tensor(
        env, ("rsi_joints", *(j for j, _ in items)), lambda: [env.robot.joint_index(j) for j, _ in items]
    )
    out[:, cols] = torch.stack(uniform_columns(env, [r for _, r in items]), 1)
    return out


@register("event")
def reference_state_init(
    env: Any,
    env_mask: torch.Tensor,
    absolute_ratio: float = 0.5,
    phase_range: list | None = None,
    base: dict | None = None,
    joint_pos_absolute: dict | None = None,
    joint_pos_noise: dict | None = None,
    joint_vel_noise: dict | None = None,
) -> None:
    """Place the masked robots on the reference (Table S8(F)): with probability ``absolute_ratio`` at its start,
    else at phase ``|u|``, ``u ~ U[phase_range]`` (default [-0.9, 0.9], read as U[0, 0.9]).

    ``base``: ``{x, y, z, roll, pitch, yaw, lin_vel_x|y|z, ang_vel_x|y|z: [lo, hi]}`` added to the reference's
    base state (S8(B) "+ ref."; orientation and velocity noise in the bike frame). Joints (S8(C)): an episode at the
    start draws ``joint_pos_absolute`` ``{joint: [lo, hi]}`` "from scratch", at zero velocity, the wheels rolling at
    the reference's speed; an episode along the reference takes the reference's joints plus ``joint_pos_noise``
    and ``joint_vel_noise``. Run it after the mass/CoM randomisation (the root velocity is set at the randomised CoM).
    """
    state = imitation_state(env)
    lo, hi = phase_range or (-0.9, 0.9)
    ratio = state.absolute_ratio if state.absolute_ratio is not None else absolute_ratio
    b = base or {}
    draws = uniform_columns(env, [b.get(k) for k in (*BASE_NOISE, *SPIN_NOISE)] + [(0.0, 1.0), (lo, hi)])
    (dx, dy, dz, droll, dpitch, dyaw, vx, vy, vz, wx, wy, wz, u_abs, u_phase) = draws
    absolute = u_abs < ratio
    phase = torch.where(absolute, torch.zeros_like(u_phase), u_phase.abs().clamp(0.0, 1.0))
    ref = state.track.sample(phase)
    quat = quat_mul(ref.quat, quat_from_euler_xyz(droll, dpitch, dyaw))
    pos = ref.pos + torch.stack((dx, dy, dz), 1)
    omega = ref.ang_vel + quat_rotate(quat, torch.stack((wx, wy, wz), 1))
    v_origin = ref.lin_vel + quat_rotate(quat, torch.stack((vx, vy, vz), 1))
    v_com = v_origin + torch.linalg.cross(omega, quat_rotate(quat, root_com(env)), dim=1)  # Newton: COM velocity
    present = state.track.present
    scratch = _joint_noise(env, joint_pos_absolute)
    listed = cached_tensor(
        env,
        ("rsi_scratch", *(joint_pos_absolute or {})),
        lambda: [name in (joint_pos_absolute or {}) for name in env.robot.joint_names],
        torch.bool,
    )
    q_abs = torch.where(listed, scratch, ref.joint_pos)
    qd_abs = torch.where(listed, torch.zeros_like(ref.joint_vel), ref.joint_vel)
    q_along = ref.joint_pos + _joint_noise(env, joint_pos_noise) * present
    qd_along = ref.joint_vel + _joint_noise(env, joint_vel_noise) * present
    a = absolute[:, None]
    env.sim.reset_envs(
        env_mask,
        pos,
        quat,
        root_lin_vel=v_com,
        root_ang_vel=omega,
        joint_pos=torch.where(a, q_abs, q_along),
        joint_vel=torch.where(a, qd_abs, qd_along),
    )
    state.start_phase.copy_(torch.where(env_mask, phase, state.start_phase))
    state.absolute.copy_(torch.where(env_mask, absolute, state.absolute))
