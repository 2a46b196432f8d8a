"""Terrain curriculum of the waypoint-following tasks (paper, Curriculum Learning; after Rudin et al. 2022)."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp.terrain import ring_world


@register("curriculum")
def terrain_levels(env: Any, env_mask: torch.Tensor, command: str = "goal", radius: float = 1.0) -> dict:
    """At reset, move an env's terrain level up when its episode ended within ``radius`` [m] of the goal of
    command ``command`` and down otherwise, clipped to ``[0, L - 1]``; the next ring world uses the new level.

    Runs before the reset, so the robot still stands where the episode ended. Logs the mean, min and max level
    and the fraction of envs on each level (``Curriculum/<term>/level_<k>``).
    """
    state = ring_world(env)
    distance = env.command_manager.term(command).distance()
    step = torch.where(distance < radius, 1, -1)
    new = (state.level + step).clamp(0, state.num_levels - 1)
    state.level.copy_(torch.where(env_mask, new, state.level))
    level = state.level.float()
    logs = {"mean": level.mean(), "min": level.min(), "max": level.max()}
    levels = torch.arange(state.num_levels, device=state.level.device)
    fractions = (state.level[:, None] == levels).float().mean(0)  # no bincount: it syncs with the host on CUDA
    for k in range(state.num_levels):
        logs[f"level_{k}"] = fractions[k]
    return logs
