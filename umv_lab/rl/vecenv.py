"""Thin adapter from ManagerBasedRlEnv to rsl-rl's VecEnv interface."""

from __future__ import annotations

from typing import Any

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from umv_lab.envs.manager_based_rl_env import ManagerBasedRlEnv


class RslRlVecEnv(VecEnv):
    """Exposes observation groups as a TensorDict and passes ``time_outs`` for value bootstrapping."""

    def __init__(self, env: ManagerBasedRlEnv, run_cfg: dict[str, Any] | None = None) -> None:
        self.env = env
        self.num_envs = env.num_envs
        self.num_actions = env.action_manager.action_dim
        self.max_episode_length = env.max_episode_length
        self.device = env.device
        self.cfg = run_cfg or {}

    @property
    def episode_length_buf(self) -> torch.Tensor:
        return self.env.episode_length_buf

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        self.env.episode_length_buf.copy_(value)

    def _obs(self, obs: dict[str, torch.Tensor]) -> TensorDict:
        return TensorDict(obs, batch_size=[self.num_envs], device=self.device)

    def get_observations(self) -> TensorDict:
        return self._obs(self.env.obs)

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        obs, rew, dones, extras = self.env.step(actions)
        return self._obs(obs), rew, dones.long(), extras
