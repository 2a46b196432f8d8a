"""Rewards of motion imitation (Table S7): the imitation set (A) while the phase is below 1, the post-imitation
set (B) after it; the regularisation rows (C) use the shared terms of ``rewards.py``. Each term has ``active``:
``during`` (phase < 1), ``after`` (phase >= 1) or ``always``. Readings: ``docs/imitation_tasks.md``."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp.imitation import gate, imitation_state
from umv_lab.mdp.indexing import cached_tensor, joint_columns
from umv_lab.utils.math import quat_angle_between


def reference_columns(env: Any, joints: list) -> torch.Tensor:
    """Env columns of ``joints``, checked against the reference (a ConfigError naming its joints if one lacks)."""
    state = imitation_state(env)
    return cached_tensor(env, ("reference_joint", *joints), lambda: state.track.columns(joints, "imitation rewards"))


@register("reward")
def reference_position_exp(env: Any, sigma: float = 1.0, active: str = "during") -> torch.Tensor:
    """Table S7(A) "base position reference tracking" ``exp(-||p_base - p_ref||^2 / sigma^2)`` (the minus sign of a
    tracking kernel added to the printed ``exp(||.||^2)``)."""
    ref = imitation_state(env).reference()
    err = torch.linalg.vector_norm(env.robot.root_pos - ref.pos, dim=1)
    return torch.exp(-err.square() / sigma**2) * gate(env, active)


@register("reward")
def reference_orientation_exp(env: Any, sigma: float = 1.0, active: str = "during") -> torch.Tensor:
    """Table S7(A) "base orientation reference tracking" ``exp(-d_angle(q_base, q_ref)^2 / sigma^2)``, ``d_angle``
    the smallest rotation angle between the two orientations."""
    ref = imitation_state(env).reference()
    angle = quat_angle_between(env.robot.root_quat, ref.quat)
    return torch.exp(-angle.square() / sigma**2) * gate(env, active)


@register("reward")
def reference_joint_pos_exp(env: Any, joints: list, sigma: float = 1.0, active: str = "during") -> torch.Tensor:
    """Table S7(A) "joint positions reference tracking" ``exp(-||q_j - q_j,ref||^2 / sigma^2)`` over ``joints``."""
    cols = reference_columns(env, joints)
    ref = imitation_state(env).reference()
    err = (env.robot.joint_pos[:, cols] - ref.joint_pos[:, cols]).square().sum(1)
    return torch.exp(-err / sigma**2) * gate(env, active)


@register("reward")
def default_joint_pos_exp(env: Any, joints: list, alpha: float = 1.0, active: str = "after") -> torch.Tensor:
    """Table S7(B) "default joint positions" ``exp(-alpha_pd ||q_body||^2)`` over ``joints`` (the default pose has
    every joint at 0: crouched)."""
    q = env.robot.joint_pos[:, joint_columns(env, joints)]
    return torch.exp(-alpha * q.square().sum(1)) * gate(env, active)


@register("reward")
def joint_jitter(env: Any, joints: list, active: str = "after") -> torch.Tensor:
    """Table S7(B) "jitter penalty" ``sum qd^2 + sum |qd|`` over ``joints`` (negative weight)."""
    qd = env.robot.joint_vel[:, joint_columns(env, joints)]
    return (qd.square().sum(1) + qd.abs().sum(1)) * gate(env, active)


@register("reward")
def base_lin_vel_l2(env: Any, active: str = "after") -> torch.Tensor:
    """Table S7(B) "velocity penalty" ``||v_base||^2`` (world linear velocity of the bike; negative weight)."""
    return env.robot.root_lin_vel_w.square().sum(1) * gate(env, active)
