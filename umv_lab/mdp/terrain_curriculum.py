"""Terrain curriculum of the waypoint-following tasks (paper, Curriculum Learning; after Rudin et al. 2022)."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp.terrain import ring_world


@register("curriculum")
def terrain_levels(
    env: Any,
    env_mask: torch.Tensor,
    command: str = "goal",
    radius: float = 1.0,
    demote_fraction: float = 0.0,
    hold_flat: bool = False,
) -> dict:
    """At reset, move an env's terrain level up when its episode ended within ``radius`` [m] of the goal of
    command ``command``, down when it ended farther than ``demote_fraction`` of the goal's distance at the
    episode's start (0: whenever it did not go up), clipped to ``[0, L - 1]``; with ``hold_flat`` an episode
    in a flat world (no tables) keeps its level. The next ring world uses the new level.

    Runs before the reset, so the robot still stands where the episode ended. Logs the mean, min and max level
    and the fraction of envs on each level (``Curriculum/<term>/level_<k>``).
    """
    state = ring_world(env)
    goal = env.command_manager.term(command)
    distance = goal.distance()
    up = distance < radius
    down = ~up & (distance > demote_fraction * goal.start_distance)
    step = up.long() - down.long()
    if hold_flat:
        step = torch.where(state.flat, 0, step)
    new = (state.level + step).clamp(0, state.num_levels - 1)
    state.level.copy_(torch.where(env_mask, new, state.level))
    level = state.level.float()
    logs = {"mean": level.mean(), "min": level.min(), "max": level.max()}
    levels = torch.arange(state.num_levels, device=state.level.device)
    fractions = (state.level[:, None] == levels).float().mean(0)  # no bincount: it syncs with the host on CUDA
    for k in range(state.num_levels):
        logs[f"level_{k}"] = fractions[k]
    return logs
