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

    Runs before the reset, so the robot still stands where the episode ended. Logs the mean, min and max level,
    the fraction of envs on each level (``Curriculum/<term>/level_<k>``) and ``success_top``: of the envs whose
    latest episode ran at the top level with tables (tables of ``(1 - 0.5 / (L - 1)) max_height`` to
    ``max_height``: 94-100 cm in the jump tasks), the fraction that ended within the command's
    ``success_radius`` (0 while none has; the JumpUp success at 100 cm of issue 15 during training).
    """
    state = ring_world(env)
    goal = env.command_manager.term(command)
    distance = goal.distance()
    up = distance < radius
    down = ~up & (distance > demote_fraction * goal.start_distance)
    step = up.long() - down.long()
    at_top = env_mask & (state.level == state.num_levels - 1) & ~state.flat
    reached = (distance < goal.success_radius).float()
    state.top_outcome.copy_(torch.where(at_top, reached, torch.where(env_mask, torch.nan, state.top_outcome)))
    if hold_flat:
        step = torch.where(state.flat, 0, step)
    new = (state.level + step).clamp(0, state.num_levels - 1)
    state.level.copy_(torch.where(env_mask, new, state.level))
    level = state.level.float()
    known = ~state.top_outcome.isnan()
    success_top = state.top_outcome.nan_to_num(0.0).sum() / known.sum().clamp(min=1)
    logs = {"mean": level.mean(), "min": level.min(), "max": level.max(), "success_top": success_top}
    levels = torch.arange(state.num_levels, device=state.level.device)
    fractions = (state.level[:, None] == levels).float().mean(0)  # no bincount: it syncs with the host on CUDA
    for k in range(state.num_levels):
        logs[f"level_{k}"] = fractions[k]
    return logs
