"""Thin adapter from ManagerBasedRlEnv to rsl-rl's VecEnv interface."""

from __future__ import annotations

from typing import Any

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from umv_lab.envs.manager_based_rl_env import ManagerBasedRlEnv


class RslRlVecEnv(VecEnv):
    """Exposes observation groups as a TensorDict and passes ``time_outs`` for value bootstrapping.

    rsl-rl's runner checks every step's observations and rewards for NaN on the host (four
    synchronisations per step); with ``check_for_nan`` (default true) this adapter does the same check
    on the device and reads its verdict once per ``num_steps_per_env`` steps, raising rsl-rl's error.
    """

    def __init__(self, env: ManagerBasedRlEnv, run_cfg: dict[str, Any] | None = None) -> None:
        self.env = env
        self.num_envs = env.num_envs
        self.num_actions = env.action_manager.action_dim
        self.max_episode_length = env.max_episode_length
        self.device = env.device
        self.cfg = run_cfg or {}
        agent = self.cfg.get("agent") or {}
        self.check_for_nan = bool(agent.get("check_for_nan", True))
        self._check_every = int(agent.get("num_steps_per_env", 1))
        self._steps = 0
        self._nan_seen = torch.zeros(len(env.obs) + 1, dtype=torch.bool, device=env.device)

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
        if self.check_for_nan:
            self._watch_nan(obs, rew)
        return self._obs(obs), rew, dones.long(), extras

    def _watch_nan(self, obs: dict[str, torch.Tensor], rew: torch.Tensor) -> None:
        seen = torch.stack([torch.isnan(x).any() for x in (*obs.values(), rew)])
        self._nan_seen |= seen
        self._steps += 1
        if self._steps % self._check_every == 0 and bool(self._nan_seen.any()):  # one host read per iteration
            where = [*(f"observation group '{g}'" for g in obs), "rewards"][int(self._nan_seen.int().argmax())]
            raise ValueError(
                f"The {where} returned by the environment contain NaN values (umv_lab checks once per "
                "iteration). This usually indicates a bug in the environment's step() or reset()."
            )
