"""Rewards of guided tracking (Table S6) that exist for the guideline; the style and regularisation rows use the
shared terms of ``rewards.py``. Readings of the rows: ``docs/guided_tasks.md``."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp import kernels
from umv_lab.mdp.rewards import track_lin_vel_x_exp


@register("reward")
def guideline_progress(env: Any, command: str = "guide", max_speed: float | None = None) -> torch.Tensor:
    """Table S6(A) "guideline tracking", read as ``(d_{t-1} - d_t) / dt`` with ``d = ||x_bike - p_goal||``,
    ``p_goal`` of the last command update and ``dt`` the policy step: the speed [m/s] at which the bike closed in
    on the tracking point (Isaac Lab's potential-based progress, whose potential is ``-d / dt``). The reward
    manager multiplies every term by ``dt`` again, so a per-step distance would be paid ~50x less than a rate
    (``docs/guided_tasks.md``). ``max_speed`` [m/s]: the rate is capped there (the guideline's pace), else a policy
    that races along a curved guideline earns more than one that follows it with the key orientation (a 1.2 m
    turn at 3 m/s needs a 37 deg lean). 0 outside the guideline (before the trigger, after completion)."""
    cmd = env.command_manager.term(command)
    rate = (cmd.goal_distance - cmd.distance_to_goal()) / env.step_dt
    if max_speed is not None:
        rate = rate.clamp(max=float(max_speed))
    return rate * cmd.active.float()


@register("reward")
def keyframe_orientation_exp(env: Any, command: str = "guide", sigma: float = 1.0) -> torch.Tensor:
    """Table S6(A) "keyframe orientation tracking" ``exp(-2 arccos(|q_t . q_i|) / sigma^2)`` (the minus sign a
    tracking kernel needs; ``2 arccos|q_t . q_i|`` is the angle between the bike's orientation and the key
    orientation at the progress). 0 outside the guideline."""
    cmd = env.command_manager.term(command)
    return kernels.exp_kernel(cmd.orientation_error(), sigma) * cmd.active.float()


@register("reward")
def keyframe_orientation_progress(env: Any, command: str = "guide") -> torch.Tensor:
    """Table S6(A) "keyframe orientation tracking", its second form ``-(theta_t - theta_{t-1})``, read as a rate
    like the tracking row: ``(theta_{t-1} - theta_t) / dt`` [rad/s], ``theta`` the angle to the key orientation of
    the last command update. Unlike the kernel form it pays nothing for holding an orientation, so a robot that
    stops on the guideline earns nothing by staying (``docs/guided_tasks.md``). 0 outside the guideline."""
    cmd = env.command_manager.term(command)
    return (cmd.key_error - cmd.orientation_error()) * cmd.active.float() / env.step_dt


@register("reward")
def guided_lin_vel_x_exp(env: Any, twist: str = "twist", command: str = "guide", sigma: float = 1.0) -> torch.Tensor:
    """``exp(-|v_x - v_c^x| / sigma^2)`` while the guideline is not running (before the trigger, after
    completion): the drive's forward-speed row (Table S5) for the twist command that Table S1 gives guided
    tracking; Table S6 has no row for it (docs/guided_tasks.md)."""
    cmd = env.command_manager.term(command)
    return track_lin_vel_x_exp(env, twist, sigma) * (~cmd.active).float()
