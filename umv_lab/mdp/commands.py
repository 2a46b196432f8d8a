"""Command terms: what a policy is asked to do."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp.sampling import uniform_columns


@register("command", "twist")
class TwistCommand:
    """SE2 twist command ``(v_x, omega_z)`` in the bike frame, resampled every ``resampling_s``.

    ``standing_ratio`` of the samples are zero (track stand). Metrics: mean absolute tracking error of
    forward speed and yaw rate over each finished episode.
    """

    def __init__(
        self,
        env: Any,
        lin_vel_x: list | tuple = (0.0, 3.0),
        yaw_rate: list | tuple = (-1.0, 1.0),
        resampling_s: list | tuple = (4.0, 6.0),
        standing_ratio: float = 0.0,
    ) -> None:
        self.env = env
        n, dev = env.num_envs, env.device
        self.ranges = (tuple(lin_vel_x), tuple(yaw_rate))
        self.resampling_s = tuple(resampling_s)
        self.standing_ratio = standing_ratio
        self.command = torch.zeros(n, 2, device=dev)
        self.timer = torch.zeros(n, device=dev)
        self._err_sum = torch.zeros(n, 2, device=dev)
        self._steps = torch.zeros(n, device=dev)
        self._last_err = torch.zeros(n, 2, device=dev)
        self._seen = torch.zeros(n, dtype=torch.bool, device=dev)
        self.resample(torch.ones(n, dtype=torch.bool, device=dev))

    def resample(self, mask: torch.Tensor) -> None:
        """Draw new commands and timers for ``mask``."""
        vx, wz, timer, u = uniform_columns(self.env, [self.ranges[0], self.ranges[1], self.resampling_s, (0.0, 1.0)])
        new = torch.stack((vx, wz), 1) * (u >= self.standing_ratio).unsqueeze(1)  # standing: a zero command
        self.command.copy_(torch.where(mask.unsqueeze(1), new, self.command))
        self.timer.copy_(torch.where(mask, timer, self.timer))

    def update(self, dt: float) -> None:
        robot = self.env.robot
        measured = torch.stack((robot.root_lin_vel_b[:, 0], robot.root_ang_vel_w[:, 2]), dim=1)
        self._err_sum += (measured - self.command).abs()
        self._steps += 1
        self.timer -= dt
        self.resample(self.timer <= 0)

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        err = self._err_sum / self._steps.clamp(min=1).unsqueeze(1)
        finished = env_mask & (self._steps > 0)
        self._last_err.copy_(torch.where(finished.unsqueeze(1), err, self._last_err))
        self._seen |= finished
        keep = (~env_mask).float()
        self._err_sum.mul_(keep.unsqueeze(1))
        self._steps.mul_(keep)
        self.resample(env_mask)
        count = self._seen.sum().clamp(min=1)
        mean = (self._last_err * self._seen.unsqueeze(1)).sum(0) / count
        return {"error_lin_vel_x": mean[0], "error_yaw_rate": mean[1]}

    def describe(self) -> dict[str, Any]:
        return {"layout": ["lin_vel_x [m/s]", "yaw_rate [rad/s]"], "ranges": [list(r) for r in self.ranges]}
