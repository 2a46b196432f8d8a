"""Tracking error of an SE2-twist policy over a grid of held commands."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch

from umv_lab.eval import tracking_grid
from umv_lab.rl.policy import act

DEFAULT_SPEEDS = tracking_grid.SPEEDS
DEFAULT_YAW_RATES = tracking_grid.YAW_RATES


@dataclass
class TrackingResult:
    """Mean absolute errors per grid cell ``(len(speeds), len(yaw_rates))`` and the fall rate."""

    speeds: tuple[float, ...]
    yaw_rates: tuple[float, ...]
    lin_vel_error: torch.Tensor
    yaw_rate_error: torch.Tensor
    fall_rate: torch.Tensor

    def summary(self) -> dict[str, float]:
        return {
            "mean_lin_vel_error": float(self.lin_vel_error.mean()),
            "mean_yaw_rate_error": float(self.yaw_rate_error.mean()),
            "fall_rate": float(self.fall_rate.mean()),
        }

    def table(self) -> str:
        head = "| v_x \\ yaw rate | " + " | ".join(f"{w:+.1f}" for w in self.yaw_rates) + " |"
        lines = [head, "|---" * (len(self.yaw_rates) + 1) + "|"]
        for i, v in enumerate(self.speeds):
            cells = [
                f"{self.lin_vel_error[i, j]:.2f} / {self.yaw_rate_error[i, j]:.2f}" for j in range(len(self.yaw_rates))
            ]
            lines.append(f"| {v:.1f} m/s | " + " | ".join(cells) + " |")
        return "\n".join(lines)


@torch.no_grad()
def evaluate_tracking(
    env: Any,
    actor: Any,
    command: str = "twist",
    seconds: float = tracking_grid.SECONDS,
    settle_s: float = tracking_grid.SETTLE_S,
    speeds: tuple[float, ...] = DEFAULT_SPEEDS,
    yaw_rates: tuple[float, ...] = DEFAULT_YAW_RATES,
) -> TrackingResult:
    """Hold each grid command in ``env.num_envs / cells`` environments; average errors after settling.

    The definition (grid, episode length, errors, falls) is ``umv_lab/eval/tracking_grid.py``'s, which
    ``umv sim2sim`` shares: errors count at every step after settling, whatever happens; an environment
    that terminates is reset and keeps being measured; the fall rate is the fraction of environments
    that terminated at least once. Interval events (pushes) are off.
    """
    n = env.num_envs
    cells = len(speeds) * len(yaw_rates)
    if n % cells:
        raise ValueError(f"num_envs ({n}) must be a multiple of the grid size ({cells})")
    dev = env.device
    grid = torch.tensor(tracking_grid.grid(speeds, yaw_rates), device=dev).repeat(n // cells, 1)
    cmd_term = env.command_manager.term(command)
    cmd_term.resampling_s = (1e9, 1e9)
    env.event_manager.disable_mode("interval")
    obs = env.reset()
    cmd_term.command.copy_(grid)
    obs = env.observation_manager.compute()
    alive = torch.ones(n, dtype=torch.bool, device=dev)
    err_sum = torch.zeros(n, 2, device=dev)
    count = torch.zeros(n, device=dev)
    steps, settle = tracking_grid.step_counts(env.step_dt, seconds, settle_s)
    for k in range(steps):
        obs, _, _, extras = env.step(act(actor, obs, n))
        cmd_term.command.copy_(grid)
        obs = env.observation_manager.compute()
        alive &= ~extras["terminated"]
        if k >= settle:
            r = env.robot
            measured = torch.stack((r.root_lin_vel_b[:, 0], r.root_ang_vel_w[:, 2]), dim=1)
            err_sum += (measured - grid).abs()
            count += 1
    err = (err_sum / count.clamp(min=1).unsqueeze(1)).view(-1, cells, 2)
    valid = (count > 0).view(-1, cells).float()
    mean_err = (err * valid.unsqueeze(2)).sum(0) / valid.sum(0).clamp(min=1).unsqueeze(1)
    shape = (len(speeds), len(yaw_rates))
    fall = (~alive).view(-1, cells).float().mean(0)
    return TrackingResult(
        tuple(speeds),
        tuple(yaw_rates),
        mean_err[:, 0].view(shape).cpu(),
        mean_err[:, 1].view(shape).cpu(),
        fall.view(shape).cpu(),
    )
