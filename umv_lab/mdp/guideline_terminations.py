"""Terminations of guided tracking (Table S9(d), column "Guided Tracking"): guideline and keyframe deviation."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register


@register("termination")
def guideline_deviation(env: Any, command: str = "guide", margin: float = 0.5, max_lag: float = 1.0) -> torch.Tensor:
    """While the guideline runs: the bike's root more than ``margin`` [m] from the guideline (nearest point ahead
    of the progress), or the progress more than ``max_lag`` [m] behind a pace of the command's ``min_speed``
    (a robot that stops on the guideline deviates from it in time)."""
    cmd = env.command_manager.term(command)
    _, dist = cmd.nearest()
    return cmd.active & ((dist > margin) | (cmd.lag() > max_lag))


@register("termination")
def keyframe_deviation(env: Any, command: str = "guide", margin: float = 1.0) -> torch.Tensor:
    """More than ``margin`` [rad] from the key orientation at the progress while the guideline runs; outside
    it (driving before the trigger and after completion) more than ``margin`` from upright (the level keyframe)."""
    cmd = env.command_manager.term(command)
    tilt = torch.acos((-env.robot.projected_gravity[:, 2]).clamp(-1.0, 1.0))
    return torch.where(cmd.active, cmd.orientation_error(), tilt) > margin
