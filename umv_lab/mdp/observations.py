"""Observation terms of Table S1."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp.indexing import body_columns


@register("observation")
def base_ang_vel(env: Any) -> torch.Tensor:
    """Bike angular velocity in the bike frame (IMU gyro) ``(N, 3)``."""
    return env.robot.root_ang_vel_b


@register("observation")
def base_lin_vel(env: Any) -> torch.Tensor:
    """Bike linear velocity in the bike frame ``(N, 3)`` (privileged)."""
    return env.robot.root_lin_vel_b


@register("observation")
def projected_gravity(env: Any) -> torch.Tensor:
    """Gravity direction in the bike frame ``(N, 3)``."""
    return env.robot.projected_gravity


@register("observation")
def joint_pos(env: Any, joint: str) -> torch.Tensor:
    """Position of one joint ``(N, 1)``."""
    return env.robot.joint_pos[:, env.robot.joint_index(joint)].unsqueeze(1)


@register("observation")
def joint_vel(env: Any, joint: str) -> torch.Tensor:
    """Velocity of one joint ``(N, 1)``."""
    return env.robot.joint_vel[:, env.robot.joint_index(joint)].unsqueeze(1)


@register("observation")
def last_action(env: Any) -> torch.Tensor:
    """The previous raw policy action ``(N, A)``."""
    return env.action_manager.action


@register("observation")
def generated_command(env: Any, command: str) -> torch.Tensor:
    """The current value of a command term ``(N, D)``."""
    return env.command_manager.get(command)


@register("observation")
def base_height(env: Any) -> torch.Tensor:
    """Bike height above the world ground plane ``(N, 1)``."""
    return env.robot.root_pos[:, 2:3]


@register("observation")
def com_offset(env: Any, bodies: list) -> torch.Tensor:
    """``(N, 3 x len(bodies))`` [m]: the Table S8(A) centre-of-mass offsets of ``bodies`` in their link frames, a
    privileged (critic) term: the offsets are drawn at reset and no sensor sees them."""
    return env.randomizer.com_offset[:, body_columns(env, bodies)].flatten(1)
