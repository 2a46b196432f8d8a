"""Reward terms (Tables S3-S7). Each returns an unweighted ``(N,)`` value; weights live in the task."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp import kernels
from umv_lab.mdp.indexing import actuator_columns, contact_columns, joint_columns
from umv_lab.mdp.terminations import motor_effort_threshold
from umv_lab.robot import params as robot_params


@register("reward")
def stay_alive(env: Any) -> torch.Tensor:
    """Constant 1 while the episode runs."""
    return torch.ones(env.num_envs, device=env.device)


@register("reward")
def is_terminated(env: Any) -> torch.Tensor:
    """1 on the step an episode ends by a termination (not a time-out): a termination penalty (negative weight)
    where the rewards after a task can sum below zero, so that ending the episode would otherwise pay."""
    return env.termination_manager.terminated.float()


@register("reward")
def track_lin_vel_x_exp(env: Any, command: str = "twist", sigma: float = 1.0) -> torch.Tensor:
    """``exp(-|v_x - v_c^x| / sigma^2)`` with ``v_x`` the bike's forward speed (Table S5)."""
    error = env.robot.root_lin_vel_b[:, 0] - env.command_manager.get(command)[:, 0]
    return kernels.exp_kernel(error, sigma)


@register("reward")
def track_yaw_rate_exp(env: Any, command: str = "twist", sigma: float = 1.0) -> torch.Tensor:
    """``exp(-|omega_z - omega_c^z| / sigma^2)`` with ``omega_z`` the world yaw rate (Table S5)."""
    error = env.robot.root_ang_vel_w[:, 2] - env.command_manager.get(command)[:, 1]
    return kernels.exp_kernel(error, sigma)


@register("reward")
def action_rate_l1(env: Any, joints: list) -> torch.Tensor:
    """``sum_j |a_j - a_{j,t-1}|`` over the processed setpoints of ``joints``."""
    am = env.action_manager
    cols = actuator_columns(env, joints)
    return (am.processed[:, cols] - am.prev_processed[:, cols]).abs().sum(1)


@register("reward")
def joint_torques_l1(env: Any, joints: list | None = None) -> torch.Tensor:
    """``sum_j |tau_j|`` of the applied torques (all actuated joints if ``joints`` is None)."""
    act = env.sim.actuator
    cols = actuator_columns(env, joints or act.joint_names)
    return act.tau[:, cols].abs().sum(1)


@register("reward")
def motor_effort_excess(env: Any, ratio: float = 1.0, reference: str = "stall") -> torch.Tensor:
    """``sum_j relu(|tau_cmd_j| / threshold_j - 1)``: how far the PD commands reach past ``ratio`` x a motor
    reference (:func:`~umv_lab.mdp.terminations.motor_effort_threshold`); the graded companion of the
    motor-effort termination, so that a policy learns to stop short of it (negative weight)."""
    excess = env.sim.actuator.tau_cmd.abs() / motor_effort_threshold(env, ratio, reference) - 1.0
    return excess.clamp(min=0.0).sum(1)


@register("reward")
def joint_vel_l1(env: Any, joints: list) -> torch.Tensor:
    """``sum_j |qd_j|``."""
    return env.robot.joint_vel[:, joint_columns(env, joints)].abs().sum(1)


@register("reward")
def joint_vel_above(env: Any, joint: str, limit: float) -> torch.Tensor:
    """``1`` when ``|qd_joint| > limit`` (Table S6(C) "q_w velocity limit", 77 rad/s)."""
    return (env.robot.joint_vel[:, joint_columns(env, [joint])[0]].abs() > limit).float()


@register("reward")
def joint_power_l1(env: Any, joints: list | None = None) -> torch.Tensor:
    """Mechanical power ``sum_j |tau_j * qd_j|``."""
    act = env.sim.actuator
    names = joints or act.joint_names
    tau = act.tau[:, actuator_columns(env, names)]
    return (tau * env.robot.joint_vel[:, joint_columns(env, names)]).abs().sum(1)


@register("reward")
def joint_out_of_limits(env: Any, joint: str, margin: float = 0.05) -> torch.Tensor:
    """``1`` when the joint leaves ``[lower + margin, upper - margin]`` of its range (indicator rows)."""
    jp = robot_params.joint_params(env.sim.cfg.robot_version)[joint]
    q = env.robot.joint_pos[:, env.robot.joint_index(joint)]
    return ((q < jp.lower + margin) | (q > jp.upper - margin)).float()


@register("reward")
def joint_limit_excess(env: Any, joint: str, side: str, scale: float, margin: float = 0.05) -> torch.Tensor:
    """``|q - q_lim| / scale`` beyond the soft limit on ``side`` ('upper' or 'lower'), else 0 (Table S3).

    The paper's rows ``|q_h - q_h,max| / 0.05`` are read as penalties on the excess beyond the limit
    (see docs/paper_deviations.md); the soft limit sits ``margin`` inside the hard one.
    """
    jp = robot_params.joint_params(env.sim.cfg.robot_version)[joint]
    q = env.robot.joint_pos[:, env.robot.joint_index(joint)]
    if side == "upper":
        return (q - (jp.upper - margin)).clamp(min=0.0) / scale
    return ((jp.lower + margin) - q).clamp(min=0.0) / scale


@register("reward")
def joint_near_zero_exp(env: Any, joint: str, sigma: float = 0.5) -> torch.Tensor:
    """``exp(-|q_j| / sigma^2)``: the 'near zero' rows, read as a kernel peaking at zero."""
    return kernels.exp_kernel(env.robot.joint_pos[:, env.robot.joint_index(joint)], sigma)


@register("reward")
def flat_orientation_l1(env: Any, axis: int = 1) -> torch.Tensor:
    """``|g_axis|`` of projected gravity: lateral lean (roll) for axis 1."""
    return env.robot.projected_gravity[:, axis].abs()


@register("reward")
def lin_vel_above_l2(env: Any, threshold: float = 2.5) -> torch.Tensor:
    """``max(v - threshold, 0)^2`` of the bike's forward speed."""
    return (env.robot.root_lin_vel_b[:, 0] - threshold).clamp(min=0.0).square()


@register("reward")
def yaw_rate_l1(env: Any) -> torch.Tensor:
    """``|omega_z|``."""
    return env.robot.root_ang_vel_w[:, 2].abs()


@register("reward")
def contact_force_above(env: Any, bodies: list, threshold: float = 350.0) -> torch.Tensor:
    """``1`` when any of ``bodies`` saw a contact force above ``threshold`` [N] during the step."""
    return (env.sim.contacts.peak[:, contact_columns(env, bodies)] > threshold).any(1).float()
