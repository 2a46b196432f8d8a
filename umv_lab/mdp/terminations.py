"""Termination terms of Table S9 (constraints as terminations) and the time-out."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp.indexing import contact_columns
from umv_lab.robot import params as robot_params


@register("termination")
def time_out(env: Any) -> torch.Tensor:
    """Episode reached its maximum length (not a failure: PPO bootstraps)."""
    return env.episode_length_buf >= env.max_episode_length


@register("termination")
def joint_pos_limit(env: Any, joint: str, margin: float = 0.0) -> torch.Tensor:
    """Joint beyond its range widened by ``margin`` [rad] (MuJoCo limits are soft)."""
    jp = robot_params.joint_params(env.sim.cfg.robot_version)[joint]
    q = env.robot.joint_pos[:, env.robot.joint_index(joint)]
    return (q < jp.lower - margin) | (q > jp.upper + margin)


@register("termination")
def joint_vel_limit(env: Any, joint: str, limit: float | None = None) -> torch.Tensor:
    """``|qd| > limit``; the limit defaults to the joint's motor velocity limit (77 rad/s for q_w)."""
    if limit is None:
        limit = robot_params.joint_params(env.sim.cfg.robot_version)[joint].velocity_limit
    return env.robot.joint_vel[:, env.robot.joint_index(joint)].abs() > limit


@register("termination")
def body_contact(env: Any, bodies: list, threshold: float = 1.0) -> torch.Tensor:
    """Any of ``bodies`` touched the ground or an obstacle with more than ``threshold`` [N]."""
    return (env.sim.contacts.peak[:, contact_columns(env, bodies)] > threshold).any(1)


@register("termination")
def base_ang_vel_limit(env: Any, limit: float = 10.0) -> torch.Tensor:
    """Bike angular speed above ``limit`` [rad/s]."""
    return torch.linalg.vector_norm(env.robot.root_ang_vel_w, dim=1) > limit


@register("termination")
def motor_effort_limit(env: Any, ratio: float = 1.0, reference: str = "envelope") -> torch.Tensor:
    """A PD torque command beyond ``ratio`` times a motor reference on any actuated joint.

    ``reference``: ``"envelope"``, the torque the motors can give at their present speed (it falls to zero at
    the back-EMF limit, so a push at full speed exceeds any ratio), or ``"stall"``, the joint's current-limited
    torque at rest (speed-independent). docs/paper_deviations.md gives the reading the tasks use.
    """
    return (env.sim.actuator.tau_cmd.abs() > motor_effort_threshold(env, ratio, reference) + 1e-6).any(1)


def motor_effort_threshold(env: Any, ratio: float = 1.0, reference: str = "envelope") -> torch.Tensor:
    """``(N, J)`` the torque over which :func:`motor_effort_limit` ends an episode (its ``ratio`` x reference)."""
    act = env.sim.actuator
    if reference == "stall":
        return ratio * act.stall_torque * act.strength
    if reference != "envelope":
        raise ValueError(f"motor_effort_limit: unknown reference '{reference}'; valid: envelope, stall")
    return ratio * act.tau_limit


@register("termination")
def wheel_contact_force_limit(env: Any, threshold: float = 2000.0) -> torch.Tensor:
    """A wheel hit the ground harder than ``threshold`` [N] (the 'high contact velocity' guard)."""
    return (env.sim.contacts.peak[:, contact_columns(env, ("front_wheel", "rear_wheel"))] > threshold).any(1)
